// The point branch, DenseFusion and the heads as one device graph (host/point_branch.h,
// host/fusion_heads.h) against the composed CPU reference (tests/support/point_reference.h) on
// the tiny configuration with random weights: FPS indices of every SA level exactly, the point
// features, segmentation logits, keypoint and centre offsets within the conformance tolerance.
// Both ways of handling DenseFusion's global feature are checked against the same reference.
#include <gtest/gtest.h>

#include <cmath>

#include "host/fusion_heads.h"
#include "host/point_branch.h"
#include "kernels/broadcast_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/global_feature_param.h"
#include "tests/support/point_clouds.h"
#include "tests/support/point_reference.h"

namespace pvn3d::test {
namespace {

// [x, y, z, r, g, b, nx, ny, nz] x N: xyz in a 0.2 m box 0.6 m from the camera (the tiny radii
// suit it), colours 0-255, unit normals.
std::vector<float> make_cloud(int64_t n) {
  std::vector<float> cloud = random_cloud(n, "branch_xyz", 0.1f, 0.02f, -0.03f, 0.6f);
  const auto colours = random_uniform(static_cast<size_t>(3 * n), "branch_rgb", 0.0f, 255.0f);
  auto normals = random_uniform(static_cast<size_t>(3 * n), "branch_nrm");
  for (int64_t i = 0; i < n; ++i) {
    const float len = std::sqrt(normals[i] * normals[i] + normals[n + i] * normals[n + i] +
                                normals[2 * n + i] * normals[2 * n + i]) +
                      1e-6f;
    for (int64_t r = 0; r < 3; ++r)
      normals[r * n + i] /= len;
  }
  cloud.insert(cloud.end(), colours.begin(), colours.end());
  cloud.insert(cloud.end(), normals.begin(), normals.end());
  return cloud;
}

class PointBranchTest : public DeviceTest, public ::testing::WithParamInterface<GlobalFeature> {};

TEST_P(PointBranchTest, MatchesComposedReferenceOnTiny) {
  const GlobalFeature mode = GetParam();
  const NetworkConfig config = NetworkConfig::tiny();
  const WeightStore weights = random_weights(config, 11);
  const int64_t n = config.num_points;
  const int64_t rgb = config.rgb_feature_channels();
  const std::vector<float> cloud = make_cloud(n);
  const std::vector<float> rgb_emb = random_uniform(static_cast<size_t>(rgb * n), "branch_emb");

  Graph g;
  const TensorId cloud_t = g.input("cloud", f32({3 + config.pointnet.input_features, n}));
  const TensorId rgb_t = g.input("rgb_emb", f32({rgb, n}));
  const FusionInput fusion_in = declare_fusion_input(g, config, mode);
  // The RGB branch is not part of this graph: its embedding is an input, copied into its slot.
  kernels::add_broadcast_points(g, "rgb_emb.copy", rgb_t, n, fusion_in.rgb_emb);
  const PointBranch branch = add_point_branch(g, config, weights, cloud_t, fusion_in.point_emb);
  const FusionOutput fusion = add_dense_fusion(g, config, weights, fusion_in);
  const Heads heads = add_heads(g, config, weights, fusion);
  for (size_t i = 0; i < branch.fps_idx.size(); ++i)
    g.output("fps" + std::to_string(i), branch.fps_idx[i]);
  g.output("point_features", branch.features);
  g.output("seg", heads.seg);
  g.output("kp", heads.kp);
  g.output("ctr", heads.ctr);
  if (mode == GlobalFeature::kBroadcast) g.output("fused", fusion.fused);
  ASSERT_EQ(g.desc(heads.seg), f32({config.num_classes, n}));
  ASSERT_EQ(g.desc(heads.kp), f32({3 * config.num_keypoints, n}));
  ASSERT_EQ(g.desc(heads.ctr), f32({3, n}));

  Plan plan(ctx(), g);
  plan.set_input("cloud", cloud);
  plan.set_input("rgb_emb", rgb_emb);
  plan.run();

  const PointNetworkReference want = point_network_reference(config, weights, cloud, rgb_emb);
  const std::string tag = mode == GlobalFeature::kBroadcast ? "broadcast" : "folded";
  for (size_t i = 0; i < want.fps_idx.size(); ++i) {
    const auto got = read_i32(plan, "fps" + std::to_string(i));
    const std::string diff = index_diff(got, want.fps_idx[i]);
    std::printf("[conformance] %-60s indices %s\n",
                ("point_branch_" + tag + "_sa" + std::to_string(i + 1) + "_fps").c_str(),
                diff.c_str());
    EXPECT_EQ(got, want.fps_idx[i]) << "SA level " << i + 1 << ": " << diff;
  }
  PVN3D_EXPECT_CONFORMS("point_branch_" + tag + "_features", plan.output("point_features"),
                        want.point_features);
  if (mode == GlobalFeature::kBroadcast)
    PVN3D_EXPECT_CONFORMS("point_branch_" + tag + "_fused", plan.output("fused"), want.fused);
  PVN3D_EXPECT_CONFORMS("point_branch_" + tag + "_seg", plan.output("seg"), want.seg);
  PVN3D_EXPECT_CONFORMS("point_branch_" + tag + "_kp", plan.output("kp"), want.kp);
  PVN3D_EXPECT_CONFORMS("point_branch_" + tag + "_ctr", plan.output("ctr"), want.ctr);
}

INSTANTIATE_TEST_SUITE_P(tiny, PointBranchTest, both_global_features(), global_feature_name);

}  // namespace
}  // namespace pvn3d::test
