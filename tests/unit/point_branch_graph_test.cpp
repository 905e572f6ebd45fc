// The point-branch, DenseFusion and heads builders on the full configuration, without a device:
// every official weight of those parts is read under its key with its shape, and the graph infers
// the official output shapes (the device run is tests/conformance/point_branch_test.cpp, tiny).
#include <gtest/gtest.h>

#include "host/fusion_heads.h"
#include "host/point_branch.h"
#include "runtime/error.h"

namespace pvn3d {
namespace {

TEST(PointBranchGraph, FullConfigurationHasTheOfficialShapes) {
  const NetworkConfig config = NetworkConfig::full();
  const WeightStore weights = random_weights(config, 3);
  for (GlobalFeature mode : {GlobalFeature::kFoldIntoHeads, GlobalFeature::kBroadcast}) {
    Graph g;
    const TensorId cloud = g.input("cloud", f32({9, 12288}));
    const FusionInput in = declare_fusion_input(g, config, mode);
    const PointBranch branch = add_point_branch(g, config, weights, cloud, in.point_emb);
    const FusionOutput fusion = add_dense_fusion(g, config, weights, in);
    const Heads heads = add_heads(g, config, weights, fusion);
    g.infer_all();
    EXPECT_EQ(g.desc(branch.features), f32({128, 12288}));
    const int64_t npoints[] = {2048, 1024, 512, 128}, channels[] = {96, 256, 512, 1024};
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(g.desc(branch.fps_idx[i]), i32({npoints[i]}));
      EXPECT_EQ(g.desc(branch.centres[i]), f32({3, npoints[i]}));
      EXPECT_EQ(g.desc(branch.sa_features[i]), f32({channels[i], npoints[i]}));
    }
    EXPECT_EQ(g.desc(fusion.per_point), f32({768, 12288}));
    EXPECT_EQ(g.desc(fusion.global), f32({1024, 1}));
    if (mode == GlobalFeature::kBroadcast) {
      EXPECT_EQ(g.desc(fusion.fused), f32({1792, 12288}));
    }
    EXPECT_EQ(g.desc(heads.seg), f32({22, 12288}));
    EXPECT_EQ(g.desc(heads.kp), f32({24, 12288}));
    EXPECT_EQ(g.desc(heads.ctr), f32({3, 12288}));
  }
}

TEST(PointBranchGraph, AMissingWeightIsNamed) {
  const NetworkConfig config = NetworkConfig::tiny();
  WeightStore weights;
  Graph g;
  const TensorId cloud = g.input("cloud", f32({9, config.num_points}));
  try {
    add_point_branch(g, config, weights, cloud);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pointnet2.SA_modules.0.mlps.0.layer0.conv.weight"),
              std::string::npos)
        << e.what();
  }
}

TEST(PointBranchGraph, TheCloudMustHaveNineRows) {
  const NetworkConfig config = NetworkConfig::tiny();
  const WeightStore weights = random_weights(config, 3);
  Graph g;
  const TensorId cloud = g.input("cloud", f32({6, config.num_points}));
  EXPECT_THROW(add_point_branch(g, config, weights, cloud), GraphError);
}

}  // namespace
}  // namespace pvn3d
