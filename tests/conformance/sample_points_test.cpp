// sample_points against its reference, exactly: more valid points than N (a random subset in
// raster order), exactly N, fewer (wrap-padding, with multiplicities), fewer than min_points,
// and none. Plus the properties the reference encodes: sorted, distinct, valid, uniform.
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// sample_flags, sample_mark, sample_scatter and sample_emit.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "kernels/sample_points.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct SampleCase {
  int64_t h, w, n;
  double valid_fraction;
  std::string name() const {
    return "sample_points_" + std::to_string(h) + "x" + std::to_string(w) + "_N" +
           std::to_string(n) + "_valid" + std::to_string(static_cast<int>(valid_fraction * 100));
  }
};

void PrintTo(const SampleCase& c, std::ostream* os) {
  *os << c.name();
}

std::vector<float> random_cloud(int64_t pixels, double valid, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> xyz(3 * pixels, 0.0f);
  for (int64_t i = 0; i < pixels; ++i)
    if (u(rng) < valid) xyz[2 * pixels + i] = 0.5f + u(rng);
  return xyz;
}

class SampleConformance : public DeviceTest, public ::testing::WithParamInterface<SampleCase> {};

TEST_P(SampleConformance, MatchesReference) {
  const SampleCase& c = GetParam();
  const int64_t pixels = c.h * c.w;
  const auto xyz = random_cloud(pixels, c.valid_fraction, static_cast<uint32_t>(pixels));
  const auto order = random_sample_order(pixels, 3);
  Graph g;
  auto s = add_sample_points(g, "sample", g.input("xyz", f32({3, c.h, c.w})),
                             g.input("order", i32({pixels})), c.n, 400);
  g.output("choose", s.choose);
  g.output("member", s.member);
  g.output("info", s.info);
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  plan.set_input("order", order);
  plan.run();
  const auto want = sample_points_reference(xyz, order, c.n, 400);
  PVN3D_EXPECT_EXACT(c.name() + ".choose", output_i32(plan, "choose"), want.choose);
  PVN3D_EXPECT_EXACT(c.name() + ".member", output_i32(plan, "member"), want.member);
  PVN3D_EXPECT_EXACT(c.name() + ".info", output_i32(plan, "info"), want.info);

  // The reference's own properties.
  const int64_t m = want.info[0];
  if (m > c.n) {
    EXPECT_TRUE(std::is_sorted(want.choose.begin(), want.choose.end()));
    EXPECT_EQ(std::adjacent_find(want.choose.begin(), want.choose.end()), want.choose.end());
  }
  for (int32_t q : want.choose) {
    if (m > 0) {
      EXPECT_GT(xyz[2 * pixels + q], 0.0f);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(table, SampleConformance,
                         ::testing::Values(SampleCase{60, 80, 1000, 0.7},  // M > N
                                           SampleCase{48, 64, 512, 0.9},
                                           SampleCase{17, 29, 493, 1.0},   // M = N
                                           SampleCase{30, 40, 1000, 0.5},  // wrap
                                           SampleCase{30, 40, 700, 0.2},   // M < 400
                                           SampleCase{5, 7, 10, 0.0}),     // nothing valid
                         [](const auto& info) { return info.param.name(); });

// Over many draws every valid point is equally likely to be chosen.
TEST(SamplePoints, ReferenceSubsetIsUniform) {
  const int64_t pixels = 200, n = 50;
  const auto xyz = random_cloud(pixels, 0.6, 9);
  std::vector<int> hits(pixels, 0);
  const int draws = 4000;
  for (int d = 0; d < draws; ++d) {
    const auto r = sample_points_reference(xyz, random_sample_order(pixels, d), n, 0);
    for (int32_t q : r.choose)
      ++hits[q];
  }
  int64_t m = 0;
  for (int64_t i = 0; i < pixels; ++i)
    m += xyz[2 * pixels + i] > 0;
  const double expected = draws * double(n) / m;
  for (int64_t i = 0; i < pixels; ++i) {
    if (xyz[2 * pixels + i] > 0)
      EXPECT_NEAR(hits[i], expected, 5 * std::sqrt(expected)) << "pixel " << i;
    else
      EXPECT_EQ(hits[i], 0);
  }
}

}  // namespace
}  // namespace pvn3d::test
