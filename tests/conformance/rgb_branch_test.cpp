// The whole RGB branch (host/rgb_branch.h) on the device against the branch composed from the
// CPU references (tests/support/rgb_reference.h), on NetworkConfig::tiny() with random weights
// and a 0..255 image: per pixel, at the sampled points, and with every convolution forced to the
// direct shader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "host/rgb_branch.h"
#include "kernels/gather_points.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"
#include "tests/support/rgb_reference.h"

namespace pvn3d::test {
namespace {

constexpr uint32_t kSeed = 7;

// Random weights with the BatchNorm statistics calibrated on the image, so every layer works near
// unit scale and a dropped or doubled term shows in the result.
struct Fixture {
  NetworkConfig config = NetworkConfig::tiny();
  std::vector<float> image =
      random_uniform(3 * config.height * config.width, "rgb_branch.image", 0.0f, 255.0f);
  WeightStore weights = calibrate_rgb_batchnorm(config, random_weights(config, kSeed), image, 11);
  RgbReference want = rgb_branch_reference(config, weights, image);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

std::string stats(const std::vector<float>& v) {
  double m = 0, s = 0;
  for (float x : v) {
    m = std::max(m, static_cast<double>(std::fabs(x)));
    s += static_cast<double>(x) * x;
  }
  return "max |x| " + std::to_string(m) + ", rms " + std::to_string(std::sqrt(s / v.size()));
}

// Runs the branch, checks features and embedding, returns the embedding.
std::vector<float> check_branch(Context& ctx, const RgbBranchOptions& options,
                                const std::string& label) {
  const Fixture& f = fixture();
  Graph g;
  TensorId image = g.input("image", f32({3, f.config.height, f.config.width}));
  std::vector<RgbConvLayer> layers;
  RgbBranchOptions o = options;
  o.layers = &layers;
  TensorId features = build_rgb_features(g, f.config, f.weights, image, o);
  TensorId embedding = add_rgb_final(g, f.config, f.weights, features, o);
  g.output("features", features);
  g.output("embedding", embedding);
  EXPECT_EQ(g.desc(embedding).shape,
            Shape({f.config.psp.embedding, f.config.height, f.config.width}));
  // conv1, 2 per BasicBlock, the projection shortcuts (layer2.0 and layer4.0 in tiny), four PSP
  // stages, the bottleneck, three up convs and final.
  const auto& r = f.config.resnet;
  const size_t blocks = r.blocks[0] + r.blocks[1] + r.blocks[2] + r.blocks[3];
  EXPECT_EQ(layers.size(), 1 + 2 * blocks + 2 + f.config.psp.pool_sizes.size() + 1 + 3 + 1);
  if (options.conv.algorithm == kernels::ConvAlgorithm::kAuto) {
    // The automatic choice must exercise all three algorithms in the tiny branch.
    for (auto a : {kernels::ConvAlgorithm::kDirect, kernels::ConvAlgorithm::kGemm,
                   kernels::ConvAlgorithm::kWinograd4})
      EXPECT_TRUE(std::any_of(layers.begin(), layers.end(), [a](const RgbConvLayer& l) {
        return l.algorithm == a;
      })) << kernels::conv_algorithm_name(a);
  }

  Plan plan(ctx, g);
  plan.set_input("image", f.image);
  plan.run();
  std::printf("[branch] reference embedding: %s\n", stats(f.want.embedding).c_str());
  PVN3D_EXPECT_CONFORMS(label + "_features", plan.output("features"), f.want.features);
  const std::vector<float> got = plan.output("embedding");
  PVN3D_EXPECT_CONFORMS(label + "_embedding", got, f.want.embedding);
  return got;
}

TEST_F(DeviceTest, RgbBranchTinyMatchesTheComposedReference) {
  // The automatic choice: GEMM for 1x1, Winograd F(4,3) where a 3x3 has >= 32 channels in and
  // out (tiny: layer4's 32 -> 32 and up_1), the direct shader for the rest.
  const std::vector<float> got = check_branch(ctx(), {}, "rgb_branch_tiny_auto");

  // The comparison is sharp enough to see one dropped term: the same reference without up_1's
  // conv bias (U(-0.1, 0.1) per channel) must not match.
  const Fixture& f = fixture();
  WeightStore dropped = f.weights;
  const std::string key = "cnn.model.up_1.conv.1.bias";
  const auto& bias = dropped.get(key, {f.config.psp.up[0]});
  dropped.put(key, bias.shape, std::vector<float>(bias.data.size(), 0.0f));
  const auto wrong = rgb_branch_reference(f.config, dropped, f.image).embedding;
  const Comparison c = compare(got, wrong);
  std::printf("[branch] against the reference without up_1's bias: %s\n", c.str().c_str());
  EXPECT_FALSE(c.pass);
}

TEST_F(DeviceTest, RgbBranchTinyWithEveryConvolutionDirect) {
  RgbBranchOptions o;
  o.conv.algorithm = kernels::ConvAlgorithm::kDirect;
  check_branch(ctx(), o, "rgb_branch_tiny_direct");
}

TEST_F(DeviceTest, RgbBranchAtPointsEqualsTheEmbeddingGatheredAtChoose) {
  const Fixture& f = fixture();
  const int64_t h = f.config.height, w = f.config.width, n = f.config.num_points;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(h * w - 1));
  std::vector<int32_t> choose(static_cast<size_t>(n));
  for (int32_t& i : choose)
    i = pick(rng);
  std::sort(choose.begin(), choose.end());  // raster order, as PVN3D samples them

  Graph g;
  TensorId image = g.input("image", f32({3, h, w}));
  TensorId idx = g.input("choose", i32({n}));
  TensorId y = build_rgb_branch_at_points(g, f.config, f.weights, image, idx);
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({f.config.psp.embedding, n}));
  Plan plan(ctx(), g);
  plan.set_input("image", f.image);
  plan.set_input("choose", std::span<const int32_t>(choose));
  plan.run();
  const auto want =
      kernels::gather_points_reference(f.want.embedding, f.config.psp.embedding, h * w, choose);
  PVN3D_EXPECT_CONFORMS("rgb_branch_tiny_at_points", plan.output("y"), want);
}

TEST(RgbBranch, AMissingWeightIsNamed) {
  const NetworkConfig c = NetworkConfig::tiny();
  const WeightStore full = random_weights(c, kSeed);
  WeightStore partial;
  for (const auto& [key, t] : full.tensors())
    if (key != "cnn.model.up_2.conv.3.weight") partial.put(key, t.shape, t.data);
  Graph g;
  TensorId image = g.input("image", f32({3, c.height, c.width}));
  try {
    build_rgb_branch(g, c, partial, image);
    FAIL() << "built without up_2's PReLU weight";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("cnn.model.up_2.conv.3.weight"), std::string::npos)
        << e.what();
  }
}

TEST(RgbBranch, TheImageMustHaveTheConfiguredSize) {
  const NetworkConfig c = NetworkConfig::tiny();
  const WeightStore w = random_weights(c, kSeed);
  Graph g;
  TensorId image = g.input("image", f32({3, c.height + 8, c.width}));
  EXPECT_THROW(build_rgb_branch(g, c, w, image), GraphError);
}

}  // namespace
}  // namespace pvn3d::test
