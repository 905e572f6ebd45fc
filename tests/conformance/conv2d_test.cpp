// conv2d against conv2d_reference over a table of shapes (odd sizes, every kernel size, stride,
// padding and dilation the RGB branch uses and more), through every way add_conv2d computes it:
// the direct shaders conv2d (texel) and conv2d_tiled, the GEMM for 1x1, and Winograd F(2,3) and
// F(4,3) (shaders conv2d_winograd_input and conv2d_winograd_output around GEMMs), in one band
// and split into several.
#include <gtest/gtest.h>

#include "kernels/conv2d.h"
#include "kernels/conv2d_winograd.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::Activation;
using kernels::Conv2dParams;
using kernels::Conv2dVariant;
using kernels::ConvAlgorithm;

struct ConvShape {
  int64_t cin, cout, h, w, kh, kw, sh, sw, ph, pw, dh, dw;
  Activation act;
  bool residual;
  bool bias;
};

struct ConvCase {
  ConvShape s;
  ConvAlgorithm algorithm;
  Conv2dVariant variant;  // kDirect only
  size_t band_bytes = 0;  // Winograd only; 0: the default

  Conv2dParams params() const {
    Conv2dParams p;
    p.in_channels = s.cin;
    p.out_channels = s.cout;
    p.kernel_h = s.kh;
    p.kernel_w = s.kw;
    p.stride_h = s.sh;
    p.stride_w = s.sw;
    p.pad_h = s.ph;
    p.pad_w = s.pw;
    p.dilation_h = s.dh;
    p.dilation_w = s.dw;
    p.activation = s.act;
    p.residual = s.residual;
    return p;
  }

  std::string name() const {
    std::string v = algorithm == ConvAlgorithm::kDirect
                        ? std::string(kernels::conv2d_variant_name(variant))
                        : std::string(kernels::conv_algorithm_name(algorithm));
    if (algorithm == ConvAlgorithm::kWinograd2 || algorithm == ConvAlgorithm::kWinograd4)
      v = std::string("winograd") + (algorithm == ConvAlgorithm::kWinograd2 ? "2" : "4");
    auto t = [](int64_t a, int64_t b) { return std::to_string(a) + "x" + std::to_string(b); };
    std::string n = "conv2d_" + v + "_" + std::to_string(s.cin) + "to" + std::to_string(s.cout) +
                    "_" + t(s.h, s.w) + "_k" + t(s.kh, s.kw) + "_s" + t(s.sh, s.sw) + "_p" +
                    t(s.ph, s.pw) + "_d" + t(s.dh, s.dw);
    if (s.act != Activation::kNone) n += std::string("_") + kernels::activation_name(s.act);
    if (s.residual) n += "_res";
    if (!s.bias) n += "_nobias";
    if (band_bytes) n += "_bands";
    return n;
  }
};

void PrintTo(const ConvCase& c, std::ostream* os) {
  *os << c.name();
}

constexpr Activation kNone = Activation::kNone;
constexpr Activation kRelu = Activation::kRelu;
constexpr Activation kPrelu = Activation::kPrelu;

// cin, cout, h, w, kh, kw, sh, sw, ph, pw, dh, dw, act, residual, bias
const ConvShape kShapes[] = {
    {1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 1, 1, kNone, false, true},       // degenerate
    {3, 17, 13, 17, 3, 3, 1, 1, 1, 1, 1, 1, kRelu, false, true},    // odd everything
    {3, 64, 29, 37, 7, 7, 2, 2, 3, 3, 1, 1, kRelu, false, false},   // conv1 (stem)
    {16, 8, 15, 9, 3, 3, 2, 2, 1, 1, 1, 1, kRelu, false, false},    // layer2.0.conv1
    {8, 24, 11, 21, 1, 1, 2, 2, 0, 0, 1, 1, kNone, false, false},   // layer2.0.downsample
    {5, 7, 10, 12, 3, 3, 1, 1, 2, 2, 2, 2, kPrelu, false, true},    // dilated, PReLU
    {17, 9, 7, 5, 5, 5, 1, 1, 2, 2, 1, 1, kRelu, true, true},       // 5x5 with residual
    {4, 3, 6, 31, 3, 5, 1, 2, 0, 2, 1, 2, kNone, false, true},      // asymmetric everything
    {33, 40, 12, 16, 3, 3, 1, 1, 1, 1, 1, 1, kRelu, true, false},   // a BasicBlock's conv2
    {1, 1, 3, 3, 3, 3, 1, 1, 0, 0, 1, 1, kNone, false, true},       // 1x1 output
    {24, 129, 9, 11, 3, 3, 1, 1, 1, 1, 1, 1, kPrelu, false, true},  // up_k-like, odd Cout
    {2, 5, 4, 4, 3, 3, 3, 3, 4, 4, 1, 1, kNone, false, true},       // padding wider than kernel
    {19, 13, 1, 40, 1, 1, 1, 1, 0, 0, 1, 1, kRelu, false, true},    // 1x1, one row
    {6, 10, 23, 3, 3, 3, 1, 1, 0, 1, 1, 1, kNone, false, true},     // narrow, uneven padding
    // Rows of whole rgba32f texels (W % 4 == 0), read 4 floats per fetch by conv2d (texel), with
    // the window starting 1, 2 and 3 floats into its first texel.
    {3, 64, 29, 36, 7, 7, 2, 2, 3, 3, 1, 1, kRelu, false, false},  // the stem
    {16, 8, 15, 12, 3, 3, 2, 2, 1, 1, 1, 1, kRelu, false, false},  // layer2.0.conv1
    {6, 5, 9, 8, 5, 5, 1, 1, 2, 2, 1, 1, kNone, true, true},
    {7, 9, 6, 20, 3, 3, 1, 1, 1, 1, 1, 1, kPrelu, true, true},  // also Winograd
};

bool winograd_ok(const ConvShape& s) {
  return s.kh == 3 && s.kw == 3 && s.sh == 1 && s.sw == 1 && s.dh == 1 && s.dw == 1;
}

bool gemm_ok(const ConvShape& s) {
  return s.kh == 1 && s.kw == 1 && s.sh == 1 && s.sw == 1 && s.ph == 0 && s.pw == 0 &&
         !s.residual && s.act != kPrelu;
}

std::vector<ConvCase> cases() {
  std::vector<ConvCase> all;
  for (Conv2dVariant v : {Conv2dVariant::kTexel, Conv2dVariant::kTiled})
    for (const ConvShape& s : kShapes)
      all.push_back({s, ConvAlgorithm::kDirect, v});
  for (const ConvShape& s : kShapes) {
    if (gemm_ok(s)) all.push_back({s, ConvAlgorithm::kGemm, Conv2dVariant::kAuto});
    if (!winograd_ok(s)) continue;
    for (ConvAlgorithm a : {ConvAlgorithm::kWinograd2, ConvAlgorithm::kWinograd4}) {
      all.push_back({s, a, Conv2dVariant::kAuto});
      // A budget of one tile row per band: as many bands as tile rows.
      all.push_back({s, a, Conv2dVariant::kAuto, 1});
    }
  }
  return all;
}

class Conv2dConformance : public DeviceTest, public ::testing::WithParamInterface<ConvCase> {};

TEST_P(Conv2dConformance, MatchesReference) {
  const ConvCase& c = GetParam();
  const ConvShape& s = c.s;
  const Conv2dParams p = c.params();
  const int64_t ho = p.out_h(s.h), wo = p.out_w(s.w);
  const std::string tag = c.name();
  const auto x = random_uniform(s.cin * s.h * s.w, tag + "x");
  const auto w = random_uniform(s.cout * p.gemm_k(), tag + "w", -0.5f, 0.5f);
  const auto b = s.bias ? random_uniform(s.cout, tag + "b") : std::vector<float>{};
  const auto r = s.residual ? random_uniform(s.cout * ho * wo, tag + "r") : std::vector<float>{};
  const std::vector<float> slope =
      s.act == kPrelu ? std::vector<float>{0.25f} : std::vector<float>{};

  Graph g;
  TensorId xt = g.input("x", f32({s.cin, s.h, s.w}));
  TensorId rt = s.residual ? g.input("r", f32({s.cout, ho, wo})) : TensorId{};
  kernels::Conv2dOptions options{.algorithm = c.algorithm, .variant = c.variant};
  if (c.band_bytes) options.winograd_band_bytes = c.band_bytes;
  TensorId y = kernels::add_conv2d(g, "conv", xt, p, {w, b, slope}, rt, {}, options);
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({s.cout, ho, wo}));
  if (c.band_bytes) {
    // The budget forces one band per tile row: check that the graph really has several.
    const int tile = c.algorithm == ConvAlgorithm::kWinograd2 ? 2 : 4;
    const int64_t rows = (ho + tile - 1) / tile;
    EXPECT_EQ(g.find("conv/V.b" + std::to_string(rows - 1)).has_value(), true) << rows;
  }

  std::map<std::string, std::vector<float>> inputs = {{"x", x}};
  if (s.residual) inputs["r"] = r;
  const auto got = run_graph(ctx(), g, inputs, "y");
  const auto want = kernels::conv2d_reference(x, s.h, s.w, p, w, b, r, slope);
  PVN3D_EXPECT_CONFORMS(tag, got, want);
}

INSTANTIATE_TEST_SUITE_P(table, Conv2dConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

// The descriptor-pool path (devices without push descriptors), once per shader.
TEST_F(DeviceTest, Conv2dConformsWithDescriptorPools) {
  const ConvShape s{7, 12, 9, 13, 3, 3, 1, 1, 1, 1, 1, 1, kPrelu, true, true};
  const std::pair<ConvAlgorithm, Conv2dVariant> ways[] = {
      {ConvAlgorithm::kDirect, Conv2dVariant::kTexel},
      {ConvAlgorithm::kDirect, Conv2dVariant::kTiled},
      {ConvAlgorithm::kWinograd4, Conv2dVariant::kAuto}};
  for (const auto& [algorithm, variant] : ways) {
    const ConvCase c{s, algorithm, variant};
    const Conv2dParams p = c.params();
    const std::string tag = "pool_" + c.name();
    const auto x = random_uniform(s.cin * s.h * s.w, tag + "x");
    const auto w = random_uniform(s.cout * p.gemm_k(), tag + "w", -0.5f, 0.5f);
    const auto b = random_uniform(s.cout, tag + "b");
    const auto r = random_uniform(s.cout * s.h * s.w, tag + "r");
    const std::vector<float> slope = {0.1f};
    Graph g;
    TensorId y = kernels::add_conv2d(g, "conv", g.input("x", f32({s.cin, s.h, s.w})), p,
                                     {w, b, slope}, g.input("r", f32({s.cout, s.h, s.w})), {},
                                     {.algorithm = algorithm, .variant = variant});
    g.output("y", y);
    const auto got = run_graph(pool_context(), g, {{"x", x}, {"r", r}}, "y");
    PVN3D_EXPECT_CONFORMS(tag, got, kernels::conv2d_reference(x, s.h, s.w, p, w, b, r, slope));
  }
}

// Winograd's transformed weights: U = G g G^T checked against the definition on a kernel whose
// transform is known by hand (a lone centre tap g[1][1] = 1 gives U[i][j] = G[i][1] G[j][1]).
TEST(Conv2dWinograd, WeightTransformOfACentreTap) {
  std::vector<float> g(9, 0.0f);
  g[4] = 1.0f;
  const auto u2 = kernels::winograd_weights(g, 1, 1, 2);
  const double g2[4] = {0, 0.5, -0.5, 0};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_FLOAT_EQ(u2[i * 4 + j], static_cast<float>(g2[i] * g2[j])) << i << "," << j;
  const auto u4 = kernels::winograd_weights(g, 1, 1, 4);
  const double g4[6] = {0, -1.0 / 6, 1.0 / 6, 1.0 / 12, -1.0 / 12, 0};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_FLOAT_EQ(u4[i * 6 + j], static_cast<float>(g4[i] * g4[j])) << i << "," << j;
}

TEST(Conv2dWinograd, BandsKeepTheBudgetAndCoverTheImage) {
  // up_1 at full size: 1024 -> 256 at 120 x 160, F(4,3): 30 x 40 tiles, 4.7 MiB per tile row.
  const auto t = kernels::plan_winograd(4, 1024, 256, 120, 160, size_t{64} << 20);
  EXPECT_EQ(t.tiles_y, 30);
  EXPECT_EQ(t.tiles_x, 40);
  EXPECT_GE(t.band_rows * t.bands, t.tiles_y);
  EXPECT_LT((t.bands - 1) * t.band_rows, t.tiles_y);
  EXPECT_LE(36 * 1024 * t.band_rows * t.tiles_x * 4, int64_t{64} << 20);
  EXPECT_EQ(t.padded_tiles(0) % 8, 0);
}

TEST(Conv2dParams, OutputSizesFollowPyTorch) {
  // floor((in + 2p - d (k - 1) - 1) / s) + 1
  EXPECT_EQ(Conv2dParams::square(3, 64, 7, 2, 3).out_h(480), 240);
  EXPECT_EQ(Conv2dParams::square(64, 128, 3, 2, 1).out_w(161), 81);
  EXPECT_EQ(Conv2dParams::square(1, 1, 3, 1, 2, 2).out_h(10), 10);
  EXPECT_EQ(Conv2dParams::square(1, 1, 3, 3, 4).out_h(4), 4);
}

}  // namespace
}  // namespace pvn3d::test
