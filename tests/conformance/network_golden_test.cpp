// The whole network on the device (RGB branch at `choose`, point branch, DenseFusion, heads)
// against the PyTorch reference's golden data (tests/data/golden_tiny, tools/make_golden.py):
// same model file, same rgb / cloud / choose in. The intermediates locate an error. Floats with
// the conformance rule, indices exactly; tests/data/golden_tiny/README.md justifies the
// tolerance (the float32 reference uses 0.11 of the element budget against float64; the smallest
// injected bug is 78x over it).
#include <gtest/gtest.h>

#include "tests/support/device_test.h"
#include "tests/support/global_feature_param.h"
#include "tests/support/golden.h"
#include "tests/support/network_golden.h"

namespace pvn3d::test {
namespace {

class NetworkGolden : public DeviceTest, public ::testing::WithParamInterface<GlobalFeature> {};

TEST_P(NetworkGolden, MatchesThePyTorchReference) {
  const bool broadcast = GetParam() == GlobalFeature::kBroadcast;
  const auto dir = test_data_dir("golden_tiny");
  expect_network_matches_golden(ctx(), dir / "model.pvn3d", dir / "io.safetensors", GetParam(),
                                broadcast ? "network_broadcast_" : "network_folded_");
}

INSTANTIATE_TEST_SUITE_P(tiny, NetworkGolden, both_global_features(), global_feature_name);

}  // namespace
}  // namespace pvn3d::test
