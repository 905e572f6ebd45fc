// Runs the whole network on the device on a golden folder's model and inputs and compares every
// tensor the golden file holds (tests/data/golden_tiny/README.md lists them): the RGB embedding,
// the FPS and SA1 ball-query indices (exactly), the SA and FP features, the point feature and the
// three heads (the conformance rule). Prints one line per tensor.
#pragma once

#include <filesystem>
#include <string>

#include "host/fusion_heads.h"
#include "runtime/context.h"

namespace pvn3d::test {

void expect_network_matches_golden(Context& ctx, const std::filesystem::path& model_file,
                                   const std::filesystem::path& io_file, GlobalFeature mode,
                                   const std::string& tag);

}  // namespace pvn3d::test
