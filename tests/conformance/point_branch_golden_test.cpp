// The point branch, DenseFusion and the heads on the device against the PyTorch reference's golden
// data (tests/data/golden_tiny, made by tools/make_golden.py from tools/pvn3d_ref, which follows
// the official code): same model file, same cloud and RGB embedding in, every point-branch
// intermediate the golden file holds compared. Index tensors exactly, the rest with the
// conformance rule, as tests/data/golden_tiny/README.md prescribes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "host/fusion_heads.h"
#include "host/model_file.h"
#include "host/point_branch.h"
#include "host/safetensors.h"
#include "kernels/broadcast_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/global_feature_param.h"
#include "tests/support/golden.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

// Columns [c0, c0 + cols) of a row-major [rows, width] i32 matrix.
std::vector<int32_t> columns(const std::vector<int32_t>& m, int64_t rows, int64_t width, int64_t c0,
                             int64_t cols) {
  std::vector<int32_t> out;
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c)
      out.push_back(m[r * width + c0 + c]);
  return out;
}

void expect_indices(const std::string& label, const std::vector<int32_t>& got,
                    const std::vector<int32_t>& want) {
  const std::string diff = index_diff(got, want);
  std::printf("[conformance] %-60s indices %s\n", label.c_str(), diff.c_str());
  EXPECT_EQ(got, want) << label << ": " << diff;
}

class PointBranchGolden : public DeviceTest, public ::testing::WithParamInterface<GlobalFeature> {};

TEST_P(PointBranchGolden, MatchesThePyTorchReference) {
  const GlobalFeature mode = GetParam();
  const std::filesystem::path dir = test_data_dir("golden_tiny");
  ASSERT_TRUE(std::filesystem::exists(dir / "io.safetensors"))
      << "no golden data at " << dir << " (set PVN3D_TEST_DATA to the tests/data folder)";
  const Model model = load_model((dir / "model.pvn3d").string());
  const GoldenTensors io(dir / "io.safetensors");
  const NetworkConfig& config = model.config;
  const int64_t n = config.num_points;
  const int64_t rgb = config.rgb_feature_channels();

  Graph g;
  const TensorId cloud_t = g.input("cloud", f32({3 + config.pointnet.input_features, n}));
  const TensorId rgb_t = g.input("rgb_emb", f32({rgb, n}));
  const FusionInput fusion_in = declare_fusion_input(g, config, mode);
  kernels::add_broadcast_points(g, "rgb_emb.copy", rgb_t, n, fusion_in.rgb_emb);
  const PointBranch branch =
      add_point_branch(g, config, model.weights, cloud_t, fusion_in.point_emb);
  const FusionOutput fusion = add_dense_fusion(g, config, model.weights, fusion_in);
  const Heads heads = add_heads(g, config, model.weights, fusion);
  const size_t levels = config.pointnet.sa.size();
  for (size_t i = 0; i < levels; ++i) {
    g.output("sa" + std::to_string(i + 1) + "_fps_idx", branch.fps_idx[i]);
    g.output("sa" + std::to_string(i + 1) + "_features", branch.sa_features[i]);
  }
  g.output("sa1_ball_idx", branch.ball_idx[0]);
  for (size_t i = 1; i < levels; ++i)
    g.output("fp" + std::to_string(i) + "_features", branch.fp_features[i]);
  g.output("point_feat", branch.features);
  if (mode == GlobalFeature::kBroadcast) g.output("fused", fusion.fused);
  g.output("seg", heads.seg);
  g.output("kp", heads.kp);
  g.output("ctr", heads.ctr);

  Plan plan(ctx(), g);
  plan.set_input("cloud", io.f32("cloud"));
  plan.set_input("rgb_emb", io.f32("rgb_emb"));
  plan.run();

  const std::string tag =
      std::string("golden_") + (mode == GlobalFeature::kBroadcast ? "broadcast_" : "folded_");
  for (size_t i = 0; i < levels; ++i) {
    const std::string level = "sa" + std::to_string(i + 1);
    expect_indices(tag + level + "_fps_idx", read_i32(plan, level + "_fps_idx"),
                   io.i32(level + "_fps_idx"));
    PVN3D_EXPECT_CONFORMS(tag + level + "_features", plan.output(level + "_features"),
                          io.f32(level + "_features"));
  }
  const SaConfig& sa1 = config.pointnet.sa[0];
  const std::vector<int32_t> ball = read_i32(plan, "sa1_ball_idx");
  const int64_t total = sa1.scales[0].nsample + sa1.scales[1].nsample;
  expect_indices(tag + "sa1_ball_idx0", columns(ball, sa1.npoint, total, 0, sa1.scales[0].nsample),
                 io.i32("sa1_ball_idx0"));
  expect_indices(tag + "sa1_ball_idx1",
                 columns(ball, sa1.npoint, total, sa1.scales[0].nsample, sa1.scales[1].nsample),
                 io.i32("sa1_ball_idx1"));
  for (size_t i = levels - 1; i >= 1; --i) {
    const std::string fp = "fp" + std::to_string(i) + "_features";
    PVN3D_EXPECT_CONFORMS(tag + fp, plan.output(fp), io.f32(fp));
  }
  PVN3D_EXPECT_CONFORMS(tag + "point_feat", plan.output("point_feat"), io.f32("point_feat"));
  if (mode == GlobalFeature::kBroadcast)
    PVN3D_EXPECT_CONFORMS(tag + "fused", plan.output("fused"), io.f32("fused"));
  PVN3D_EXPECT_CONFORMS(tag + "seg", plan.output("seg"), io.f32("seg"));
  PVN3D_EXPECT_CONFORMS(tag + "kp", plan.output("kp"), io.f32("kp"));
  PVN3D_EXPECT_CONFORMS(tag + "ctr", plan.output("ctr"), io.f32("ctr"));
}

INSTANTIATE_TEST_SUITE_P(tiny, PointBranchGolden, both_global_features(), global_feature_name);

}  // namespace
}  // namespace pvn3d::test
