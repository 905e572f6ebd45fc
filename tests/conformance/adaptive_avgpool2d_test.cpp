// adaptive_avgpool2d against adaptive_avgpool2d_reference on a table (the PSP's 1, 2, 3, 6 over
// odd maps, bins that overlap, outputs larger than the input), and the bin rule itself on a ramp
// whose bin means are known by hand.
#include <gtest/gtest.h>

#include "kernels/adaptive_avgpool2d.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct AdaptiveCase {
  int64_t c, h, w, oh, ow;
  std::string name() const {
    return "adaptive_avgpool2d_" + std::to_string(c) + "x" + std::to_string(h) + "x" +
           std::to_string(w) + "_to_" + std::to_string(oh) + "x" + std::to_string(ow);
  }
};

void PrintTo(const AdaptiveCase& c, std::ostream* os) {
  *os << c.name();
}

class AdaptiveAvgPool2dConformance : public DeviceTest,
                                     public ::testing::WithParamInterface<AdaptiveCase> {};

TEST_P(AdaptiveAvgPool2dConformance, MatchesReference) {
  const AdaptiveCase& c = GetParam();
  const auto x = random_uniform(c.c * c.h * c.w, c.name());
  Graph g;
  g.output("y", kernels::add_adaptive_avgpool2d(g, "pool", g.input("x", f32({c.c, c.h, c.w})), c.oh,
                                                c.ow));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS(c.name(), got,
                        kernels::adaptive_avgpool2d_reference(x, c.c, c.h, c.w, c.oh, c.ow));
}

INSTANTIATE_TEST_SUITE_P(
    table, AdaptiveAvgPool2dConformance,
    ::testing::Values(AdaptiveCase{1, 1, 1, 1, 1}, AdaptiveCase{32, 6, 8, 1, 1},
                      AdaptiveCase{32, 6, 8, 2, 2}, AdaptiveCase{32, 6, 8, 3, 3},
                      AdaptiveCase{32, 6, 8, 6, 6}, AdaptiveCase{5, 60, 80, 3, 3},
                      AdaptiveCase{5, 60, 80, 6, 6}, AdaptiveCase{3, 17, 13, 6, 5},
                      AdaptiveCase{2, 4, 3, 6, 7},  // more bins than input
                      AdaptiveCase{7, 1, 129, 1, 10}),
    [](const auto& info) { return info.param.name(); });

TEST(AdaptiveAvgPool2dBins, FollowPyTorch) {
  // 80 into 3 bins: [0, 27), [26, 54), [53, 80) (floor(i L / s), ceil((i + 1) L / s)).
  EXPECT_EQ(kernels::adaptive_bin_start(1, 3, 80), 26);
  EXPECT_EQ(kernels::adaptive_bin_end(0, 3, 80), 27);
  EXPECT_EQ(kernels::adaptive_bin_end(1, 3, 80), 54);
  EXPECT_EQ(kernels::adaptive_bin_start(2, 3, 80), 53);
  EXPECT_EQ(kernels::adaptive_bin_end(2, 3, 80), 80);
  // 3 into 6 bins: every bin has one element, [floor(i / 2), ceil((i + 1) / 2)).
  EXPECT_EQ(kernels::adaptive_bin_start(3, 6, 3), 1);
  EXPECT_EQ(kernels::adaptive_bin_end(3, 6, 3), 2);
}

TEST_F(DeviceTest, AdaptiveAvgPool2dOverlappingBinsOfARamp) {
  // x[0, 0, j] = j over a 1 x 80 row: the mean of bin [a, b) is (a + b - 1) / 2.
  std::vector<float> x(80);
  for (int j = 0; j < 80; ++j)
    x[j] = static_cast<float>(j);
  Graph g;
  g.output("y", kernels::add_adaptive_avgpool2d(g, "pool", g.input("x", f32({1, 1, 80})), 1, 3));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_FLOAT_EQ(got[0], 13.0f);  // [0, 27)
  EXPECT_FLOAT_EQ(got[1], 39.5f);  // [26, 54)
  EXPECT_FLOAT_EQ(got[2], 66.0f);  // [53, 80)
}

}  // namespace
}  // namespace pvn3d::test
