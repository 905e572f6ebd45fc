// The RGB branch at the official size (480 x 640, 64 to 512 channels): the convolution that
// needs Winograd's bands against the CPU reference, and the whole branch as PVN3D runs it
// (`final` at the sampled pixels) fitting lavapipe's 128 MiB bindings.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "host/rgb_branch.h"
#include "kernels/conv2d.h"
#include "kernels/conv2d_winograd.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

TEST_F(DeviceTest, Up3ConvolutionAtFullSizeInBands) {
  // up_3: 64 -> 64, 3x3, PReLU at 480 x 640 (11.3 GMAC). Its Winograd F(4,3) input transform is
  // 36 x 64 x 19200 floats = 177 MB, more than one binding: the default budget splits it.
  const int64_t c = 64, h = 480, w = 640;
  kernels::Conv2dParams p = kernels::Conv2dParams::square(c, c, 3, 1, 1);
  p.activation = kernels::Activation::kPrelu;
  const auto tiling =
      kernels::plan_winograd(4, c, c, h, w, kernels::Conv2dOptions{}.winograd_band_bytes);
  EXPECT_GE(tiling.bands, 3);
  const auto x = random_uniform(c * h * w, "up3.x");
  const auto wt = random_uniform(c * c * 9, "up3.w", -0.04f, 0.04f);
  const auto b = random_uniform(c, "up3.b");
  const std::vector<float> slope = {0.25f};
  Graph g;
  g.output("y",
           kernels::add_conv2d(g, "up_3.conv", g.input("x", f32({c, h, w})), p, {wt, b, slope}));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS("conv2d_winograd4_64to64_480x640_prelu_bands", got,
                        kernels::conv2d_reference(x, h, w, p, wt, b, {}, slope));
}

TEST_F(DeviceTest, RgbBranchAtFullSizeRunsWithinTheBindingLimits) {
  const NetworkConfig config = NetworkConfig::full();
  const WeightStore weights = random_weights(config, 1);
  const int64_t h = config.height, w = config.width, n = config.num_points;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(h * w - 1));
  std::vector<int32_t> choose(static_cast<size_t>(n));
  for (int32_t& i : choose)
    i = pick(rng);
  const auto image = random_uniform(3 * h * w, "full.image", 0.0f, 255.0f);

  Graph g;
  TensorId y = build_rgb_branch_at_points(g, config, weights, g.input("image", f32({3, h, w})),
                                          g.input("choose", i32({n})));
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({config.psp.embedding, n}));
  Plan plan(ctx(), g);
  plan.set_input("image", image);
  plan.set_input("choose", std::span<const int32_t>(choose));
  plan.run();
  size_t bad = 0;
  for (float v : plan.output("y"))
    bad += std::isfinite(v) ? 0 : 1;
  EXPECT_EQ(bad, 0u);
}

TEST_F(DeviceTest, PerPixelEmbeddingAtFullSizeIsRefusedNamingTheBinding) {
  // 128 x 480 x 640 floats = 150 MiB: more than one storage binding where the limit is 128 MiB.
  if (ctx().limits().max_storage_buffer_range >= uint64_t{128} * 480 * 640 * 4)
    GTEST_SKIP() << "this device binds the whole embedding";
  const NetworkConfig config = NetworkConfig::full();
  const WeightStore weights = random_weights(config, 1);
  Graph g;
  g.output("e", build_rgb_branch(g, config, weights,
                                 g.input("image", f32({3, config.height, config.width}))));
  try {
    Plan plan(ctx(), g);
    FAIL() << "a 150 MiB binding was accepted";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("more than one storage binding"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pvn3d::test
