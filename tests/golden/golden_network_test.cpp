// The whole network on the device against golden files named by the environment, for golden data
// made at test time rather than committed: PVN3D_GOLDEN_MODEL (a model file) and PVN3D_GOLDEN_IO
// (the reference's inputs and outputs for it). The scripts beside this file make the data and run
// this binary: the full official configuration (network_full_size.sh) and an official-layout
// checkpoint converted by tools/convert_checkpoint.py (checkpoint_to_device.sh).
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/support/device_test.h"
#include "tests/support/network_golden.h"

namespace pvn3d::test {
namespace {

TEST_F(DeviceTest, NetworkMatchesTheGoldenFiles) {
  const char* model = std::getenv("PVN3D_GOLDEN_MODEL");
  const char* io = std::getenv("PVN3D_GOLDEN_IO");
  const char* tag = std::getenv("PVN3D_GOLDEN_TAG");
  ASSERT_NE(model, nullptr) << "PVN3D_GOLDEN_MODEL is not set (run the scripts in tests/golden/)";
  ASSERT_NE(io, nullptr) << "PVN3D_GOLDEN_IO is not set (run the scripts in tests/golden/)";
  expect_network_matches_golden(ctx(), model, io, GlobalFeature::kFoldIntoHeads,
                                tag ? tag : "network_");
}

}  // namespace
}  // namespace pvn3d::test
