// The conv2d mode of pvn3d-bench-ops (see conv2d_bench.cpp).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "kernels/conv2d.h"

namespace pvn3d::bench {

struct Conv2dArgs {
  int64_t cin = 256, cout = 256, h = 60, w = 80, k = 3, stride = 1, pad = 1, dilation = 1;
  std::string act = "relu", algorithm = "auto", variant = "auto", gemm = "auto";
  bool residual = false;
  int reps = 5, warmup = 1;
  bool nodes = false, json = false;
};

extern const char* const kConv2dSummary;
// The mode's options, bound to `a` (validated: ranges, names of activations and algorithms).
void add_conv2d_options(CLI::App& app, Conv2dArgs& a);
// Returns the process exit status; throws cli::UsageError for a convolution that cannot exist.
int bench_conv2d(const Conv2dArgs& a);

}  // namespace pvn3d::bench
