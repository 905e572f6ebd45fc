// The whole tiny network with fp16 features (NetworkOptions::features = f16) against the PyTorch
// reference's golden data, the same files the fp32 golden test uses.
//
// What must hold, and why:
// - every index output (FPS picks) is exactly the reference's: coordinates stay f32 in fp16
//   plans, so the geometry cannot move at all;
// - every float output within a relative RMS error (sqrt of NMSE) of kMaxRelativeRms. Each op's
//   own error is one half rounding of what it stores (fp16_features_test.cpp proves that bound
//   per shader), relative RMS about 2^-11 / sqrt(3) = 2.8e-4; the network stores ~40 times
//   between input and heads, and this random (calibrated) model's layers amplify relative error
//   rather than average it out: measured on Mesa 22.3 and 25.0 lavapipe, the SA levels' outputs
//   are 1.5e-3, 2.7e-3, 4.8e-3, 6.6e-3 off, the RGB embedding 5.5e-3, the point features 2.5e-2
//   and the heads 3.0-3.3e-2. The bound is about twice the largest. What it is for: a real defect
//   (a tensor read at the wrong byte offset, a missed conversion, an overflow to infinity) is off
//   by O(1). Whether fp16 costs accuracy where it matters, with trained weights, is measured on
//   held-out frames (bench/RESULTS.md, "fp16 features").
// - the segmentation's argmax agrees with the reference's on all but kMaxArgmaxFlips of the
//   points (measured: 6 of 512), and only points whose two best logits are that close can flip.
#include <gtest/gtest.h>

#include <cmath>

#include "host/model_file.h"
#include "host/network.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/golden.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

constexpr double kMaxRelativeRms = 6e-2;
constexpr double kMaxArgmaxFlips = 0.03;

double relative_rms(const std::vector<float>& got, const std::vector<float>& want) {
  double num = 0, den = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    const double d = double{got[i]} - want[i];
    num += d * d;
    den += double{want[i]} * want[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

class NetworkFp16 : public DeviceTest {};

TEST_F(NetworkFp16, StaysWithinHalfRoundingOfThePyTorchReference) {
  if (!ctx().info().supports_fp16_storage())
    GTEST_SKIP() << "device '" << ctx().info().name << "' has no 16-bit storage buffers";
  const auto dir = test_data_dir("golden_tiny");
  const Model model = load_model((dir / "model.pvn3d").string());
  const GoldenTensors io(dir / "io.safetensors");
  const NetworkConfig& c = model.config;

  Graph g;
  const TensorId rgb = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud = g.input("cloud", f32({3 + c.pointnet.input_features, c.num_points}));
  const TensorId choose = g.input("choose", i32({c.num_points}));
  NetworkOptions options;
  options.features = DType::kF16;
  const NetworkTensors net = build_network(g, c, model.weights, rgb, cloud, choose, options);
  ASSERT_EQ(g.desc(net.heads.seg).dtype, DType::kF32) << "the heads reach voting as f32";
  ASSERT_EQ(g.desc(net.rgb_emb).dtype, DType::kF16);
  g.output("rgb_emb", net.rgb_emb);
  g.output("point_feat", net.points.features);
  g.output("seg", net.heads.seg);
  g.output("kp", net.heads.kp);
  g.output("ctr", net.heads.ctr);
  std::vector<std::string> floats = {"rgb_emb", "point_feat", "seg", "kp", "ctr"};
  std::vector<std::string> indices;
  for (size_t i = 0; i < c.pointnet.sa.size(); ++i) {
    const std::string level = "sa" + std::to_string(i + 1);
    g.output(level + "_fps_idx", net.points.fps_idx[i]);
    g.output(level + "_features", net.points.sa_features[i]);
    indices.push_back(level + "_fps_idx");
    floats.push_back(level + "_features");
  }
  Plan plan(ctx(), g);
  plan.set_input("rgb", io.f32("rgb"));
  plan.set_input("cloud", io.f32("cloud"));
  plan.set_input("choose", io.i32("choose"));
  plan.run();

  for (const std::string& name : indices)
    EXPECT_EQ(read_i32(plan, name), io.i32(name)) << name;
  for (const std::string& name : floats) {
    const std::vector<float> got = plan.output(name), want = io.f32(name);
    ASSERT_EQ(got.size(), want.size()) << name;
    const double rel = relative_rms(got, want);
    std::printf("[conformance] %-60s relative RMS %.2e (bound %.0e)\n",
                ("fp16_network_" + name).c_str(), rel, kMaxRelativeRms);
    EXPECT_LE(rel, kMaxRelativeRms) << name;
  }
  const std::vector<float> seg = plan.output("seg"), want = io.f32("seg");
  const int64_t classes = c.num_classes, n = c.num_points;
  int64_t flips = 0;
  for (int64_t p = 0; p < n; ++p) {
    int64_t a = 0, b = 0;
    for (int64_t k = 1; k < classes; ++k) {
      if (seg[k * n + p] > seg[a * n + p]) a = k;
      if (want[k * n + p] > want[b * n + p]) b = k;
    }
    flips += a != b;
  }
  std::printf("[conformance] %-60s %lld of %lld points\n", "fp16_network_seg_argmax_flips",
              static_cast<long long>(flips), static_cast<long long>(n));
  EXPECT_LE(static_cast<double>(flips), kMaxArgmaxFlips * static_cast<double>(n));
}

}  // namespace
}  // namespace pvn3d::test
