// The fp16 variant of every feature op (shaders/include/precision.glsl) against its fp32 CPU
// reference, on odd and round shapes.
//
// The tolerance, and why it is tight: an fp16 plan stores features and weights as half but
// computes in fp32, so a node's only extra error is the rounding of what it reads and of what it
// writes. The reference is given exactly the half values the device reads (inputs, weights, biases
// rounded to half first, runtime/half.h), which leaves one rounding of the result:
// |got - want| <= 2^-11 |want| (half a unit in the last place of an 11-bit significand), plus the
// fp32 arithmetic's own small error, allowed as 2e-5 of the result's RMS. Any accumulation in half
// precision, a value stored twice, a dropped term or a wrong index fails this by orders of
// magnitude. Geometry (coordinates, interpolation weights, indices) stays f32 and is not rounded.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "kernels/adaptive_avgpool2d.h"
#include "kernels/broadcast_points.h"
#include "kernels/conv2d.h"
#include "kernels/convert_features.h"
#include "kernels/gather_points.h"
#include "kernels/gemm.h"
#include "kernels/group_points.h"
#include "kernels/maxpool2d.h"
#include "kernels/mean_points.h"
#include "kernels/reduce_max_groups.h"
#include "kernels/three_interpolate.h"
#include "kernels/upsample_bilinear.h"
#include "runtime/half.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/point_clouds.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::Activation;
using kernels::Conv2dParams;

// Values as the device holds them in half.
std::vector<float> halves(std::vector<float> v) {
  for (float& x : v)
    x = round_to_half(x);
  return v;
}

// Random features already representable in half.
std::vector<float> half_uniform(int64_t n, const std::string& tag, float lo = -1.0f,
                                float hi = 1.0f) {
  return halves(random_uniform(static_cast<size_t>(n), tag, lo, hi));
}

// The fp16 pass rule above; prints one line per case like PVN3D_EXPECT_CONFORMS.
void expect_one_half_rounding(const std::string& label, const std::vector<float>& got,
                              const std::vector<float>& want) {
  ASSERT_EQ(got.size(), want.size()) << label;
  double sq = 0;
  for (float w : want)
    sq += double{w} * w;
  const double rms = want.empty() ? 0 : std::sqrt(sq / static_cast<double>(want.size()));
  const double slack = 2e-5 * std::max(rms, 1e-3);
  size_t bad = 0, first = 0, nans = 0;
  double worst = 0;  // the largest error in units of the allowed error
  for (size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(got[i]) != std::isnan(want[i])) {
      ++nans;
      continue;
    }
    if (std::isnan(want[i])) continue;
    const double err = std::abs(double{got[i]} - want[i]);
    const double allowed = std::ldexp(std::abs(double{want[i]}), -11) + slack;
    worst = std::max(worst, err / allowed);
    if (err > allowed && bad++ == 0) first = i;
  }
  std::printf("[conformance] %-60s n=%zu worst=%.2f of one half rounding %s\n", label.c_str(),
              got.size(), worst, bad == 0 && nans == 0 ? "PASS" : "FAIL");
  EXPECT_EQ(nans, 0u) << label << ": NaN where the reference has none (or the reverse)";
  EXPECT_EQ(bad, 0u) << label << ": " << bad << " of " << got.size()
                     << " elements beyond one half rounding; first at " << first << ": got "
                     << got[first] << ", want " << want[first];
}

class Fp16Features : public DeviceTest {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    if (!ctx().info().supports_fp16_storage())
      GTEST_SKIP() << "device '" << ctx().info().name << "' has no 16-bit storage buffers";
  }

  // Runs `g` with the named inputs (f16 inputs are given their half values) and returns "y".
  std::vector<float> run(const Graph& g, const std::map<std::string, std::vector<float>>& inputs,
                         const std::map<std::string, std::vector<int32_t>>& indices = {}) {
    Plan plan(ctx(), g);
    for (const auto& [name, v] : inputs)
      plan.set_input(name, v);
    for (const auto& [name, v] : indices)
      plan.set_input(name, v);
    plan.run();
    EXPECT_EQ(plan.output_desc("y").dtype, DType::kF16);
    return plan.output("y");
  }
};

struct GemmShape {
  int64_t m, k, n;
};

TEST_F(Fp16Features, GemmEveryVariant) {
  const GemmShape shapes[] = {{1, 1, 1},     {3, 17, 129},  {17, 129, 1000}, {64, 64, 256},
                              {24, 1000, 3}, {40, 72, 130}, {129, 3, 17}};
  using kernels::GemmVariant;
  for (GemmVariant v :
       {GemmVariant::kTexel, GemmVariant::kTexel8x4, GemmVariant::kTexel4x8, GemmVariant::kTexel4x4,
        GemmVariant::kTiled, GemmVariant::kSubgroup, GemmVariant::kCoopMat}) {
    // The GPU variants run where the device has what they need (coopmat: not on lavapipe).
    const std::string missing = kernels::gemm_variant_unavailable(v, ctx().info(), true);
    if (!missing.empty()) {
      std::printf("[conformance] fp16_gemm_%s skipped: %s\n", kernels::gemm_variant_name(v),
                  missing.c_str());
      continue;
    }
    for (const GemmShape& s : shapes) {
      const std::string tag = std::string("fp16_gemm_") + kernels::gemm_variant_name(v) + "_M" +
                              std::to_string(s.m) + "_K" + std::to_string(s.k) + "_N" +
                              std::to_string(s.n);
      const auto x = half_uniform(s.k * s.n, tag + "x");
      const auto w = half_uniform(s.m * s.k, tag + "w", -0.5f, 0.5f);
      const auto b = half_uniform(s.m, tag + "b");
      Graph g;
      const TensorId xt = g.input("x", f16({s.k, s.n}));
      g.output("y", kernels::add_gemm(g, "gemm", xt, w, b, s.m, s.k, {.relu = true, .variant = v}));
      expect_one_half_rounding(tag, run(g, {{"x", x}}),
                               kernels::gemm_reference(x, s.k, s.n, w, b, s.m, true));
    }
  }
}

struct ConvCase {
  Conv2dParams p;
  int64_t h, w;
  kernels::ConvAlgorithm algorithm;
  kernels::Conv2dVariant variant;
};

TEST_F(Fp16Features, Conv2dEveryAlgorithm) {
  using kernels::Conv2dVariant;
  using kernels::ConvAlgorithm;
  Conv2dParams stem = Conv2dParams::square(3, 16, 7, 2, 3);
  stem.activation = Activation::kRelu;
  Conv2dParams block = Conv2dParams::square(8, 12, 3, 1, 1);
  block.activation = Activation::kRelu;
  block.residual = true;
  Conv2dParams up = Conv2dParams::square(6, 5, 3, 1, 1);
  up.activation = Activation::kPrelu;
  const Conv2dParams down = Conv2dParams::square(5, 9, 1, 2, 0);
  const std::vector<ConvCase> cases = {
      {stem, 37, 29, ConvAlgorithm::kDirect, Conv2dVariant::kTexel},
      {stem, 37, 29, ConvAlgorithm::kDirect, Conv2dVariant::kTiled},
      {block, 16, 24, ConvAlgorithm::kDirect, Conv2dVariant::kTexel},
      {block, 13, 11, ConvAlgorithm::kDirect, Conv2dVariant::kTiled},
      {block, 13, 11, ConvAlgorithm::kWinograd2, Conv2dVariant::kAuto},
      {block, 16, 24, ConvAlgorithm::kWinograd4, Conv2dVariant::kAuto},
      {up, 9, 14, ConvAlgorithm::kWinograd4, Conv2dVariant::kAuto},
      {up, 9, 14, ConvAlgorithm::kDirect, Conv2dVariant::kTexel},
      {down, 15, 17, ConvAlgorithm::kDirect, Conv2dVariant::kTexel},
      {Conv2dParams::square(7, 10, 1), 8, 8, ConvAlgorithm::kGemm, Conv2dVariant::kAuto},
  };
  for (const ConvCase& c : cases) {
    const Conv2dParams& p = c.p;
    const std::string tag =
        std::string("fp16_conv2d_") + kernels::conv_algorithm_name(c.algorithm) + "_" +
        kernels::conv2d_variant_name(c.variant) + "_" + std::to_string(p.in_channels) + "to" +
        std::to_string(p.out_channels) + "_k" + std::to_string(p.kernel_h) + "_" +
        std::to_string(c.h) + "x" + std::to_string(c.w) + "_" +
        kernels::activation_name(p.activation) + (p.residual ? "_res" : "");
    const int64_t ho = p.out_h(c.h), wo = p.out_w(c.w);
    const auto x = half_uniform(p.in_channels * c.h * c.w, tag + "x", 0.0f, 2.0f);
    const auto w = half_uniform(p.out_channels * p.gemm_k(), tag + "w", -0.3f, 0.3f);
    const auto b = half_uniform(p.out_channels, tag + "b");
    const auto res = half_uniform(p.out_channels * ho * wo, tag + "r");
    const std::vector<float> slope =
        p.activation == Activation::kPrelu ? halves({0.25f}) : std::vector<float>{};
    Graph g;
    const TensorId xt = g.input("x", f16({p.in_channels, c.h, c.w}));
    const TensorId rt = p.residual ? g.input("res", f16({p.out_channels, ho, wo})) : TensorId{};
    g.output("y", kernels::add_conv2d(g, "conv", xt, p, {w, b, slope}, rt, {},
                                      {.algorithm = c.algorithm, .variant = c.variant}));
    std::map<std::string, std::vector<float>> in = {{"x", x}};
    if (p.residual) in["res"] = res;
    expect_one_half_rounding(
        tag, run(g, in),
        kernels::conv2d_reference(
            x, c.h, c.w, p, w, b,
            p.residual ? std::span<const float>(res) : std::span<const float>(), slope));
  }
}

TEST_F(Fp16Features, ImageOps) {
  const int64_t c = 5, h = 13, w = 18;
  const auto x = half_uniform(c * h * w, "fp16_image_x", -3.0f, 3.0f);
  {
    const auto p = kernels::Pool2dParams::square(3, 2, 1);
    Graph g;
    g.output("y", kernels::add_maxpool2d(g, "pool", g.input("x", f16({c, h, w})), p));
    expect_one_half_rounding("fp16_maxpool2d_k3s2p1_5x13x18", run(g, {{"x", x}}),
                             kernels::maxpool2d_reference(x, c, h, w, p));
  }
  for (int64_t out : {1, 2, 3, 6}) {
    Graph g;
    g.output("y",
             kernels::add_adaptive_avgpool2d(g, "pool", g.input("x", f16({c, h, w})), out, out));
    expect_one_half_rounding("fp16_adaptive_avgpool2d_to" + std::to_string(out), run(g, {{"x", x}}),
                             kernels::adaptive_avgpool2d_reference(x, c, h, w, out, out));
  }
  for (bool align : {false, true}) {
    const auto p = align ? kernels::UpsampleParams::by_scale(2, 2, true)
                         : kernels::UpsampleParams::to_size(29, 31, false);
    Graph g;
    g.output("y", kernels::add_upsample_bilinear(g, "up", g.input("x", f16({c, h, w})), p));
    expect_one_half_rounding(
        std::string("fp16_upsample_bilinear_") + (align ? "x2_align" : "to29x31"),
        run(g, {{"x", x}}), kernels::upsample_bilinear_reference(x, c, h, w, p));
  }
}

TEST_F(Fp16Features, PointOps) {
  const int64_t n = 203, channels = 7, npoint = 37, nsample = 5, total = 9, offset = 3;
  const auto xyz = random_cloud(n, "fp16_points_xyz");
  const auto centres = random_cloud(npoint, "fp16_points_centres");
  const auto features = half_uniform(channels * n, "fp16_points_f", 0.0f, 255.0f);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(n - 1));
  std::vector<int32_t> idx(static_cast<size_t>(npoint * total));
  for (int32_t& v : idx)
    v = pick(rng);
  {
    Graph g;
    g.output("y", kernels::add_group_points(g, "group", g.input("xyz", f32({3, n})),
                                            g.input("f", f16({channels, n})),
                                            g.input("c", f32({3, npoint})),
                                            g.input("idx", i32({npoint, total})), offset, nsample));
    expect_one_half_rounding(
        "fp16_group_points_N203_C7_P37",
        run(g, {{"xyz", xyz}, {"f", features}, {"c", centres}}, {{"idx", idx}}),
        kernels::group_points_reference(xyz, features, channels, n, centres, npoint, idx, total,
                                        offset, nsample));
  }
  {
    const auto grouped = half_uniform(channels * npoint * nsample, "fp16_grouped", -5.0f, 5.0f);
    Graph g;
    g.output("y", kernels::add_reduce_max_groups(g, "max",
                                                 g.input("x", f16({channels, npoint, nsample}))));
    expect_one_half_rounding(
        "fp16_reduce_max_groups_C7_P37_S5", run(g, {{"x", grouped}}),
        kernels::reduce_max_groups_reference(grouped, channels * npoint, nsample));
  }
  {
    std::vector<int32_t> nn(static_cast<size_t>(3 * n));
    std::uniform_int_distribution<int32_t> near(0, static_cast<int32_t>(npoint - 1));
    for (int32_t& v : nn)
      v = near(rng);
    std::vector<float> weight = random_uniform(static_cast<size_t>(3 * n), "fp16_w", 0.0f, 1.0f);
    for (int64_t i = 0; i < n; ++i) {
      const float s = weight[3 * i] + weight[3 * i + 1] + weight[3 * i + 2];
      for (int j = 0; j < 3; ++j)
        weight[3 * i + j] /= s;
    }
    const auto known = half_uniform(channels * npoint, "fp16_known", -4.0f, 4.0f);
    Graph g;
    g.output("y", kernels::add_three_interpolate(g, "interp", g.input("f", f16({channels, npoint})),
                                                 g.input("idx", i32({n, 3})),
                                                 g.input("w", f32({n, 3}))));
    expect_one_half_rounding(
        "fp16_three_interpolate_C7_m37_N203", run(g, {{"f", known}, {"w", weight}}, {{"idx", nn}}),
        kernels::three_interpolate_reference(known, channels, npoint, nn, weight, n));
  }
  {
    Graph g;
    g.output("y", kernels::add_mean_points(g, "mean", g.input("x", f16({channels, n}))));
    expect_one_half_rounding("fp16_mean_points_C7_N203", run(g, {{"x", features}}),
                             kernels::mean_points_reference(features, channels, n));
  }
  {
    std::vector<int32_t> choose(static_cast<size_t>(npoint));
    for (int32_t& v : choose)
      v = pick(rng);
    choose[0] = -1;  // outside [0, P): gives 0
    Graph g;
    g.output("y", kernels::add_gather_points(g, "gather", g.input("x", f16({channels, n})),
                                             g.input("idx", i32({npoint}))));
    expect_one_half_rounding("fp16_gather_points_C7_P203_N37",
                             run(g, {{"x", features}}, {{"idx", choose}}),
                             kernels::gather_points_reference(features, channels, n, choose));
  }
  for (int64_t cols : {int64_t{1}, n}) {
    const auto x = half_uniform(channels * cols, "fp16_broadcast" + std::to_string(cols));
    Graph g;
    g.output("y",
             kernels::add_broadcast_points(g, "repeat", g.input("x", f16({channels, cols})), n));
    expect_one_half_rounding("fp16_broadcast_points_C7_from" + std::to_string(cols),
                             run(g, {{"x", x}}),
                             kernels::broadcast_points_reference(x, channels, cols, n));
  }
}

// ConvertFeaturesOp's shaders, features_to_f16 and features_to_f32.
// f32 -> f16 must round exactly as the host's float_to_half (to nearest, ties to even), over
// normal values, subnormals, overflow and the ties themselves; f16 -> f32 must be exact.
TEST_F(Fp16Features, ConversionRoundsToNearestEven) {
  std::vector<float> x = random_uniform(3001, "fp16_convert", -70000.0f, 70000.0f);
  const std::vector<float> special = {0.0f,
                                      -0.0f,
                                      1.0f,
                                      65504.0f,
                                      65519.0f,
                                      65520.0f,
                                      -65520.0f,
                                      1e-8f,
                                      3e-8f,
                                      6.1e-5f,
                                      6.0e-5f,
                                      1.0f + std::ldexp(1.0f, -11),
                                      1.0f + 3 * std::ldexp(1.0f, -11),
                                      2049.0f,
                                      2051.0f,
                                      std::ldexp(1.0f, -25),
                                      std::ldexp(1.5f, -25)};
  x.insert(x.end(), special.begin(), special.end());
  for (int i = 0; i < 200; ++i)
    x.push_back(std::ldexp(static_cast<float>(i) + 0.5f, -24));  // subnormal ties
  const int64_t n = static_cast<int64_t>(x.size());
  Graph g;
  const TensorId half =
      kernels::add_convert_features(g, "to16", g.input("x", f32({n})), DType::kF16);
  g.output("h", half);
  g.output("back", kernels::add_convert_features(g, "to32", half, DType::kF32));
  Plan plan(ctx(), g);
  plan.set_input("x", x);
  plan.run();
  // read_output widens the f16 output exactly (and one-to-one), so comparing the widened values
  // bit for bit compares the halves.
  const std::vector<float> h = plan.output("h");
  const std::vector<float> back = plan.output("back");
  size_t wrong = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const float want = half_to_float(float_to_half(x[i]));
    if (std::bit_cast<uint32_t>(h[i]) != std::bit_cast<uint32_t>(want) && wrong++ < 5)
      ADD_FAILURE() << x[i] << ": device " << h[i] << ", expected " << want;
    if (std::bit_cast<uint32_t>(back[i]) != std::bit_cast<uint32_t>(h[i]))
      ADD_FAILURE() << "f16 -> f32 of " << h[i] << " gave " << back[i];
  }
  EXPECT_EQ(wrong, 0u);
}

TEST_F(Fp16Features, MixedPrecisionIsRefusedNamingTheInput) {
  Graph g;
  const TensorId x = g.input("x", f16({4, 8}));
  const TensorId w = g.constant("w", Shape{4, 8}, std::vector<float>(32, 0.5f));  // f32
  const TensorId b = g.constant("b", Shape{8}, std::vector<float>(8, 0.0f), DType::kF16);
  g.add1("gemm", std::make_shared<kernels::GemmOp>(3, 4, kernels::GemmOptions{}), {x, w, b});
  try {
    g.infer_all();
    FAIL() << "an f32 weight for f16 features was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("packed weight"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pvn3d::test
