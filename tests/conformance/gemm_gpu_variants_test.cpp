// The GEMM variants offered only where the device has what they need: gemm_subgroup (subgroup
// shuffles; lavapipe has them, at subgroup size 8, or 4 with LP_NATIVE_VECTOR_WIDTH=128, see
// tests/CMakeLists.txt) and gemm_coopmat (VK_NV_cooperative_matrix, fp16 operands; lavapipe does
// not have it, so its cases are skipped there, by name, with the reason). Both against
// gemm_reference on aligned and odd shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "kernels/gemm.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::GemmVariant;

struct GpuGemmCase {
  int64_t m, k, n;
  bool relu;
  bool bias;
  GemmVariant variant = GemmVariant::kSubgroup;

  std::string name() const {
    return std::string("gemm_") + kernels::gemm_variant_name(variant) + "_M" + std::to_string(m) +
           "_K" + std::to_string(k) + "_N" + std::to_string(n) + (relu ? "_relu" : "") +
           (bias ? "" : "_nobias");
  }
};

void PrintTo(const GpuGemmCase& c, std::ostream* os) {
  *os << c.name();
}

// Round and odd in every dimension, against the 8-row blocks and 512-column workgroups of
// gemm_subgroup and the 16 x 16 (or 16 x 8) matrices and 16-deep slices of gemm_coopmat: one row
// or column, fewer than a block, one past a block, K shorter and longer than a slice, and a K
// that is not a multiple of the k's one subgroup round covers.
std::vector<GpuGemmCase> cases() {
  const std::vector<GpuGemmCase> shapes = {
      {1, 1, 1, false, true},      {3, 17, 129, true, true},   {8, 8, 8, false, false},
      {17, 129, 1000, true, true}, {129, 3, 17, false, true},  {64, 64, 256, true, false},
      {5, 33, 91, true, true},     {24, 1000, 3, false, true}, {1000, 7, 5, true, true},
      {16, 16, 16, false, true},   {33, 15, 257, false, true}, {128, 262, 1024, true, true},
  };
  std::vector<GpuGemmCase> all;
  for (GemmVariant v : {GemmVariant::kSubgroup, GemmVariant::kCoopMat})
    for (GpuGemmCase c : shapes) {
      c.variant = v;
      all.push_back(c);
    }
  return all;
}

// v rounded to the nearest fp16 value (ties to even), as gemm_coopmat stages its operands. By
// hand, not through _Float16, which clang 14 (the sanitizer build) lacks on x86-64: an fp16 value
// of magnitude in [2^e, 2^(e+1)) is a multiple of 2^(e - 10), below 2^-14 of 2^-24; 65520 and
// more round to infinity.
float round_to_fp16(float v) {
  const float a = std::fabs(v);
  if (!std::isfinite(a)) return v;
  if (a >= 65520.0f) return std::copysign(std::numeric_limits<float>::infinity(), v);
  int e = 0;
  std::frexp(a, &e);  // a = m 2^e, m in [0.5, 1)
  const float ulp = std::ldexp(1.0f, std::max(e - 1, -14) - 10);
  return std::copysign(std::nearbyint(a / ulp) * ulp, v);  // nearest, ties to even
}

std::vector<float> rounded_to_fp16(std::vector<float> v) {
  for (float& e : v)
    e = round_to_fp16(e);
  return v;
}

// The rounding itself, on values worked out by hand (fp16 has 10 fraction bits; numpy.float16
// gives the same).
TEST(RoundToFp16, MatchesHandWorkedValues) {
  EXPECT_EQ(round_to_fp16(1.0f), 1.0f);
  EXPECT_EQ(round_to_fp16(1.0f + 1.0f / 4096), 1.0f);                // below half an ulp (2^-10)
  EXPECT_EQ(round_to_fp16(1.0f + 1.0f / 2048), 1.0f);                // a tie, to even
  EXPECT_EQ(round_to_fp16(1.0f + 3.0f / 2048), 1.0f + 2.0f / 1024);  // a tie, to even (up)
  EXPECT_EQ(round_to_fp16(-0.1f), -0.0999755859375f);                // 1638 x 2^-14
  EXPECT_EQ(round_to_fp16(65504.0f), 65504.0f);                      // the largest finite
  EXPECT_TRUE(std::isinf(round_to_fp16(65520.0f)));
  EXPECT_EQ(round_to_fp16(std::ldexp(1.0f, -24)), std::ldexp(1.0f, -24));  // smallest subnormal
  EXPECT_EQ(round_to_fp16(std::ldexp(1.0f, -26)), 0.0f);
}

class GpuGemmConformance : public DeviceTest, public ::testing::WithParamInterface<GpuGemmCase> {};

TEST_P(GpuGemmConformance, MatchesReference) {
  const GpuGemmCase& c = GetParam();
  const bool fp16 = c.variant == GemmVariant::kCoopMat;
  const std::string missing = kernels::gemm_variant_unavailable(c.variant, ctx().info(), fp16);
  if (!missing.empty()) GTEST_SKIP() << missing;

  const auto x = random_uniform(c.k * c.n, c.name() + "x");
  const auto w = random_uniform(c.m * c.k, c.name() + "w", -0.5f, 0.5f);
  const auto b = c.bias ? random_uniform(c.m, c.name() + "b") : std::vector<float>{};
  Graph g;
  TensorId y =
      kernels::add_gemm(g, "gemm", g.input("x", f32({c.k, c.n})), w, b, c.m, c.k,
                        {.relu = c.relu, .variant = c.variant, .allow_fp16_operands = fp16});
  g.output("y", y);
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  const auto want = kernels::gemm_reference(x, c.k, c.n, w, b, c.m, c.relu);
  if (!fp16) {
    // The size the shader ran at, for the run at subgroup size 4 (tests/CMakeLists.txt) to check.
    std::printf("[gemm_subgroup] subgroup size %u\n", ctx().info().limits.subgroup_size);
    PVN3D_EXPECT_CONFORMS(c.name(), got, want);
    return;
  }
  // gemm_coopmat multiplies X and W rounded to fp16 and sums in fp32: against the reference of the
  // rounded operands it differs only by fp32 summation, the usual conformance bound.
  const auto want16 =
      kernels::gemm_reference(rounded_to_fp16(x), c.k, c.n, rounded_to_fp16(w), b, c.m, c.relu);
  PVN3D_EXPECT_CONFORMS(c.name() + "_vs_fp16_operands", got, want16);
  // Against the fp32 reference: each product carries up to 2 x 2^-11 relative error from the
  // rounding, of random sign, so the error relative to the output is about 2^-10 / sqrt(3) for
  // uniform operands; NMSE 1e-5 is (3e-3)^2, elementwise 1e-2.
  const Comparison fp32 = compare(got, want, 1e-2, 1e-5);
  EXPECT_TRUE(fp32.pass) << c.name() << " against the fp32 reference: " << fp32.str();
}

INSTANTIATE_TEST_SUITE_P(table, GpuGemmConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

// lavapipe has the subgroup operations gemm_subgroup needs: its cases above must run there, not
// skip. (Its lack of VK_NV_cooperative_matrix is why the coopmat cases skip.)
TEST_F(DeviceTest, LavapipeOffersGemmSubgroupNotCoopmat) {
  const DeviceInfo& d = ctx().info();
  if (d.driver_id != VK_DRIVER_ID_MESA_LLVMPIPE) GTEST_SKIP() << "not lavapipe: " << d.name;
  EXPECT_EQ(kernels::gemm_variant_unavailable(GemmVariant::kSubgroup, d, false), "");
  EXPECT_FALSE(d.features.cooperative_matrix_nv);
  EXPECT_NE(kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, true)
                .find("VK_NV_cooperative_matrix"),
            std::string::npos);
}

// A variant forced on a device without it is refused at plan creation, naming what is missing.
TEST_F(DeviceTest, ForcedGemmCoopmatWithoutFp16OperandsIsRefused) {
  Graph g;
  const std::vector<float> w(6, 0.5f);
  g.output("y", kernels::add_gemm(g, "gemm", g.input("x", f32({3, 5})), w, {}, 2, 3,
                                  {.variant = GemmVariant::kCoopMat}));
  try {
    run_graph(ctx(), g, {{"x", std::vector<float>(15, 1.0f)}}, "y");
    FAIL() << "a coopmat GEMM without allow_fp16_operands ran";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("allow_fp16_operands"), std::string::npos) << e.what();
  }
}

// The descriptor-pool path (devices without push descriptors) on one odd shape.
TEST_F(DeviceTest, GemmSubgroupConformsWithDescriptorPools) {
  if (const std::string missing =
          kernels::gemm_variant_unavailable(GemmVariant::kSubgroup, ctx().info(), false);
      !missing.empty())
    GTEST_SKIP() << missing;
  const int64_t m = 19, k = 45, n = 301;
  const auto x = random_uniform(k * n, "poolsubgroupx");
  const auto w = random_uniform(m * k, "poolsubgroupw");
  const auto b = random_uniform(m, "poolsubgroupb");
  Graph g;
  g.output("y", kernels::add_gemm(g, "gemm", g.input("x", f32({k, n})), w, b, m, k,
                                  {.relu = true, .variant = GemmVariant::kSubgroup}));
  const auto got = run_graph(pool_context(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS("gemm_subgroup_pool_M19_K45_N301", got,
                        kernels::gemm_reference(x, k, n, w, b, m, true));
}

}  // namespace
}  // namespace pvn3d::test
