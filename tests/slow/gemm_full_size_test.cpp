// The heads' first layer at full size, 1792 -> 1024 over N = 12288 points (22.5 GFLOP), on the
// device against the CPU reference: the one GEMM shape that carries most of the network.
#include <gtest/gtest.h>

#include "kernels/gemm.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

TEST_F(DeviceTest, GemmHeadLayerFullSize) {
  const int64_t m = 1024, k = 1792, n = 12288;
  const auto x = random_uniform(k * n, "full.x");
  const auto w = random_uniform(m * k, "full.w", -0.05f, 0.05f);
  const auto b = random_uniform(m, "full.b");
  Graph g;
  g.output("y",
           kernels::add_gemm(g, "head", g.input("x", f32({k, n})), w, b, m, k, {.relu = true}));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS("gemm_auto_M1024_K1792_N12288_relu", got,
                        kernels::gemm_reference(x, k, n, w, b, m, true));
}

}  // namespace
}  // namespace pvn3d::test
