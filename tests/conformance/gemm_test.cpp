// gemm_texel (every block size) and gemm_tiled against gemm_reference on a table of shapes, aligned
// and not.
#include <gtest/gtest.h>

#include "kernels/gemm.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::GemmVariant;

struct GemmCase {
  int64_t m, k;
  std::vector<int64_t> trailing;  // x is [k, trailing...]
  bool relu;
  bool bias;
  GemmVariant variant;

  std::string name() const {
    std::string s = std::string("gemm_") + kernels::gemm_variant_name(variant) + "_M" +
                    std::to_string(m) + "_K" + std::to_string(k) + "_N";
    for (size_t i = 0; i < trailing.size(); ++i)
      s += (i ? "x" : "") + std::to_string(trailing[i]);
    if (relu) s += "_relu";
    if (!bias) s += "_nobias";
    return s;
  }
};

void PrintTo(const GemmCase& c, std::ostream* os) {
  *os << c.name();
}

std::vector<GemmCase> cases() {
  const std::vector<GemmCase> shapes = {
      {1, 1, {1}, false, true, {}},     {3, 17, {129}, true, true, {}},
      {8, 8, {8}, false, false, {}},    {17, 129, {1000}, true, true, {}},
      {129, 3, {17}, false, true, {}},  {64, 64, {256}, true, false, {}},
      {5, 33, {7, 13}, true, true, {}}, {24, 1000, {3}, false, true, {}},
      {1000, 7, {5}, true, true, {}},   {16, 16, {4}, false, true, {}},
      {40, 72, {130}, false, true, {}}, {128, 262, {1024}, true, true, {}},
  };
  std::vector<GemmCase> all;
  for (GemmVariant v : {GemmVariant::kTexel, GemmVariant::kTexel8x4, GemmVariant::kTexel4x8,
                        GemmVariant::kTexel4x4, GemmVariant::kTiled}) {
    for (GemmCase c : shapes) {
      c.variant = v;
      all.push_back(c);
    }
  }
  return all;
}

class GemmConformance : public DeviceTest, public ::testing::WithParamInterface<GemmCase> {};

TEST_P(GemmConformance, MatchesReference) {
  const GemmCase& c = GetParam();
  std::vector<int64_t> dims = {c.k};
  dims.insert(dims.end(), c.trailing.begin(), c.trailing.end());
  const Shape xs(dims);
  const int64_t n = xs.numel_from(1);
  const auto x = random_uniform(xs.numel(), c.name() + "x");
  const auto w = random_uniform(c.m * c.k, c.name() + "w", -0.5f, 0.5f);
  const auto b = c.bias ? random_uniform(c.m, c.name() + "b") : std::vector<float>{};

  Graph g;
  TensorId xt = g.input("x", f32(xs));
  TensorId y =
      kernels::add_gemm(g, "gemm", xt, w, b, c.m, c.k, {.relu = c.relu, .variant = c.variant});
  g.output("y", y);
  std::vector<int64_t> out_dims = dims;
  out_dims[0] = c.m;
  ASSERT_EQ(g.desc(y).shape, Shape(out_dims));

  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  const auto want = kernels::gemm_reference(x, c.k, n, w, b, c.m, c.relu);
  PVN3D_EXPECT_CONFORMS(c.name(), got, want);
}

INSTANTIATE_TEST_SUITE_P(table, GemmConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

// The descriptor-pool path (devices without push descriptors) on one odd shape per variant.
TEST_F(DeviceTest, GemmConformsWithDescriptorPools) {
  for (GemmVariant v : {GemmVariant::kTexel, GemmVariant::kTexel4x4, GemmVariant::kTiled}) {
    const int64_t m = 19, k = 45, n = 301;
    const std::string tag = std::string("pool") + kernels::gemm_variant_name(v);
    const auto x = random_uniform(k * n, tag + "x");
    const auto w = random_uniform(m * k, tag + "w");
    const auto b = random_uniform(m, tag + "b");
    Graph g;
    TensorId y = kernels::add_gemm(g, "gemm", g.input("x", f32({k, n})), w, b, m, k,
                                   {.relu = true, .variant = v});
    g.output("y", y);
    const auto got = run_graph(pool_context(), g, {{"x", x}}, "y");
    PVN3D_EXPECT_CONFORMS("gemm_" + tag + "_M19_K45_N301", got,
                          kernels::gemm_reference(x, k, n, w, b, m, true));
  }
}

}  // namespace
}  // namespace pvn3d::test
