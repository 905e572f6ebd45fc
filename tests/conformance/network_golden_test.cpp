// The whole network on the device (RGB branch at `choose`, point branch, DenseFusion, heads)
// against the PyTorch reference's golden data (tests/data/golden_tiny, tools/make_golden.py):
// same model file, same rgb / cloud / choose in. The intermediates locate an error: the RGB
// embedding (RGB branch), the FPS indices and the point feature (point branch), then the heads.
// Floats with the conformance rule, indices exactly (tests/data/golden_tiny/README.md says why
// that tolerance: the float32 reference is within 0.11 of the budget of float64; the smallest
// injected bug is 78x over it).
#include <gtest/gtest.h>

#include "host/model_file.h"
#include "host/network.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/golden.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

class NetworkGolden : public DeviceTest, public ::testing::WithParamInterface<GlobalFeature> {};

TEST_P(NetworkGolden, MatchesThePyTorchReference) {
  const auto dir = test_data_dir("golden_tiny");
  const Model model = load_model((dir / "model.pvn3d").string());
  const GoldenTensors io(dir / "io.safetensors");
  const NetworkConfig& c = model.config;

  Graph g;
  const TensorId rgb = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud = g.input("cloud", f32({3 + c.pointnet.input_features, c.num_points}));
  const TensorId choose = g.input("choose", i32({c.num_points}));
  NetworkOptions options;
  options.global = GetParam();
  const NetworkTensors net = build_network(g, c, model.weights, rgb, cloud, choose, options);
  g.output("rgb_emb", net.rgb_emb);
  g.output("sa1_fps_idx", net.points.fps_idx[0]);
  g.output("point_feat", net.points.features);
  g.output("seg", net.heads.seg);
  g.output("kp", net.heads.kp);
  g.output("ctr", net.heads.ctr);

  Plan plan(ctx(), g);
  plan.set_input("rgb", io.f32("rgb"));
  plan.set_input("cloud", io.f32("cloud"));
  plan.set_input("choose", io.i32("choose"));
  plan.run();

  const std::string tag = std::string("network_") +
                          (GetParam() == GlobalFeature::kBroadcast ? "broadcast_" : "folded_");
  PVN3D_EXPECT_CONFORMS(tag + "rgb_emb", plan.output("rgb_emb"), io.f32("rgb_emb"));
  EXPECT_EQ(read_i32(plan, "sa1_fps_idx"), io.i32("sa1_fps_idx"));
  PVN3D_EXPECT_CONFORMS(tag + "point_feat", plan.output("point_feat"), io.f32("point_feat"));
  PVN3D_EXPECT_CONFORMS(tag + "seg", plan.output("seg"), io.f32("seg"));
  PVN3D_EXPECT_CONFORMS(tag + "kp", plan.output("kp"), io.f32("kp"));
  PVN3D_EXPECT_CONFORMS(tag + "ctr", plan.output("ctr"), io.f32("ctr"));
}

INSTANTIATE_TEST_SUITE_P(tiny, NetworkGolden,
                         ::testing::Values(GlobalFeature::kFoldIntoHeads,
                                           GlobalFeature::kBroadcast),
                         [](const auto& info) {
                           return info.param == GlobalFeature::kBroadcast ? "broadcast" : "folded";
                         });

}  // namespace
}  // namespace pvn3d::test
