// maxpool2d against maxpool2d_reference on a table of shapes and windows, plus the PyTorch rules
// the table cannot show on random data: padding never wins (-inf), a NaN does.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kernels/maxpool2d.h"
#include "runtime/error.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::Pool2dParams;

struct PoolCase {
  int64_t c, h, w;
  Pool2dParams p;
  std::string name() const {
    auto t = [](int64_t a, int64_t b) { return std::to_string(a) + "x" + std::to_string(b); };
    return "maxpool2d_" + std::to_string(c) + "x" + t(h, w) + "_k" + t(p.kernel_h, p.kernel_w) +
           "_s" + t(p.stride_h, p.stride_w) + "_p" + t(p.pad_h, p.pad_w) + "_d" +
           t(p.dilation_h, p.dilation_w);
  }
};

void PrintTo(const PoolCase& c, std::ostream* os) {
  *os << c.name();
}

class MaxPool2dConformance : public DeviceTest, public ::testing::WithParamInterface<PoolCase> {};

TEST_P(MaxPool2dConformance, MatchesReference) {
  const PoolCase& c = GetParam();
  const auto x = random_uniform(c.c * c.h * c.w, c.name(), -3.0f, 1.0f);
  Graph g;
  TensorId y = kernels::add_maxpool2d(g, "pool", g.input("x", f32({c.c, c.h, c.w})), c.p);
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({c.c, c.p.out_h(c.h), c.p.out_w(c.w)}));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS(c.name(), got, kernels::maxpool2d_reference(x, c.c, c.h, c.w, c.p));
}

INSTANTIATE_TEST_SUITE_P(
    table, MaxPool2dConformance,
    ::testing::Values(PoolCase{1, 1, 1, Pool2dParams::square(1, 1, 0)},
                      PoolCase{1, 1, 1, Pool2dParams::square(3, 2, 1)},    // one real element
                      PoolCase{8, 24, 32, Pool2dParams::square(3, 2, 1)},  // the stem's pool
                      PoolCase{3, 17, 13, Pool2dParams::square(3, 2, 1)},
                      PoolCase{5, 129, 3, Pool2dParams::square(3, 2, 1)},
                      PoolCase{2, 9, 10, Pool2dParams::square(2, 2, 0)},
                      PoolCase{7, 11, 19, Pool2dParams::square(5, 3, 2)},
                      PoolCase{4, 12, 15, Pool2dParams::square(3, 1, 1, 2)},
                      PoolCase{3, 10, 21, Pool2dParams{2, 4, 1, 3, 1, 2, 1, 1}}),
    [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, MaxPool2dPaddingNeverWinsAndNanDoes) {
  // All-negative input: a zero-padded pool would return 0 at the border, PyTorch's -inf padding
  // returns the largest real neighbour.
  const int64_t h = 4, w = 5;
  std::vector<float> x(h * w);
  for (int64_t i = 0; i < h * w; ++i)
    x[i] = -10.0f - static_cast<float>(i);
  x[2 * w + 4] = std::numeric_limits<float>::quiet_NaN();
  Graph g;
  g.output("y", kernels::add_maxpool2d(g, "pool", g.input("x", f32({1, h, w})),
                                       {3, 3, 2, 2, 1, 1, 1, 1}));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  // Outputs 2 x 3; window of (0, 0) covers rows 0-1, cols 0-1: the max is x[0] = -10.
  ASSERT_EQ(got.size(), 6u);
  EXPECT_EQ(got[0], -10.0f);
  EXPECT_EQ(got[1], -11.0f);                  // rows 0-1, cols 1-3
  EXPECT_EQ(got[2], -13.0f);                  // rows 0-1, cols 3-4
  EXPECT_EQ(got[3], -15.0f);                  // rows 1-3, cols 0-1
  EXPECT_EQ(got[4], -16.0f);                  // rows 1-3, cols 1-3
  EXPECT_TRUE(std::isnan(got[5])) << got[5];  // rows 1-3, cols 3-4 hold the NaN
}

TEST(MaxPool2dParams, RefusesPaddingOverHalfTheKernel) {
  Graph g;
  TensorId x = g.input("x", f32({1, 8, 8}));
  EXPECT_THROW(kernels::add_maxpool2d(g, "pool", x, Pool2dParams::square(3, 2, 2)),
               std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d::test
