// --precision auto|fp32|fp16 for the commands that run the network (EstimatorOptions::precision).
#pragma once

#include <string>

#include "host/cli/cli_options.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d::cli {

inline void add_precision_option(CLI::App& app, std::string& value) {
  app.add_option("--precision", value,
                 "how the network stores features: auto (fp32 on CPU devices, fp16 on GPUs with "
                 "16-bit storage), fp32 or fp16 (fp32 arithmetic either way)")
      ->type_name("P")
      ->check(one_of({"auto", "fp32", "fp16"}));
}

// The value checked by add_precision_option.
inline Precision parse_precision_option(const std::string& value) {
  if (value == "fp32") return Precision::kFp32;
  if (value == "fp16") return Precision::kFp16;
  return Precision::kAuto;
}

}  // namespace pvn3d::cli
