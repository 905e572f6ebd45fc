// gather_points (`choose`) against gather_points_reference: [C, P] and [C, H, W] features,
// repeated, unsorted and out-of-range indices (which must give zeros).
#include <gtest/gtest.h>

#include <random>

#include "kernels/gather_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct GatherCase {
  std::vector<int64_t> x_shape;
  int64_t n;
  bool out_of_range;
  std::string name() const {
    std::string s = "gather_points_";
    for (size_t i = 0; i < x_shape.size(); ++i)
      s += (i ? "x" : "") + std::to_string(x_shape[i]);
    s += "_n" + std::to_string(n);
    return out_of_range ? s + "_bad_indices" : s;
  }
};

void PrintTo(const GatherCase& c, std::ostream* os) {
  *os << c.name();
}

class GatherPointsConformance : public DeviceTest,
                                public ::testing::WithParamInterface<GatherCase> {};

TEST_P(GatherPointsConformance, MatchesReference) {
  const GatherCase& c = GetParam();
  const Shape xs(c.x_shape);
  const int64_t ch = xs[0], p = xs.numel_from(1);
  const auto x = random_uniform(xs.numel(), c.name());
  std::mt19937 rng(static_cast<uint32_t>(c.n * 31 + p));
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(p - 1));
  std::vector<int32_t> idx(static_cast<size_t>(c.n));
  for (int32_t& i : idx)
    i = pick(rng);
  if (c.out_of_range) {
    idx.front() = -1;
    idx.back() = static_cast<int32_t>(p);
    idx[idx.size() / 2] = INT32_MAX;
  }
  Graph g;
  TensorId y =
      kernels::add_gather_points(g, "choose", g.input("x", f32(xs)), g.input("idx", i32({c.n})));
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({ch, c.n}));
  Plan plan(ctx(), g);
  plan.set_input("x", x);
  plan.set_input("idx", std::span<const int32_t>(idx));
  plan.run();
  const auto want = kernels::gather_points_reference(x, ch, p, idx);
  PVN3D_EXPECT_CONFORMS(c.name(), plan.output("y"), want);
  if (c.out_of_range) {
    EXPECT_EQ(want[0], 0.0f);  // the reference's own rule, checked by hand
  }
}

INSTANTIATE_TEST_SUITE_P(
    table, GatherPointsConformance,
    ::testing::Values(GatherCase{{1, 1}, 1, false}, GatherCase{{16, 48, 64}, 512, false},
                      GatherCase{{3, 17, 13}, 1000, false}, GatherCase{{129, 7}, 3, false},
                      GatherCase{{5, 300}, 129, true}, GatherCase{{64, 6, 8}, 17, true}),
    [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, GatherPointsPicksTheFlatPixel) {
  // x[c, y, x] = 100 c + 10 y + x on a 2 x 3 x 4 image: index 7 is pixel (1, 3).
  std::vector<float> x(2 * 3 * 4);
  for (int c = 0; c < 2; ++c)
    for (int yy = 0; yy < 3; ++yy)
      for (int xx = 0; xx < 4; ++xx)
        x[(c * 3 + yy) * 4 + xx] = static_cast<float>(100 * c + 10 * yy + xx);
  const std::vector<int32_t> idx = {7, 0, 11, 7};
  Graph g;
  g.output("y", kernels::add_gather_points(g, "choose", g.input("x", f32({2, 3, 4})),
                                           g.input("idx", i32({4}))));
  Plan plan(ctx(), g);
  plan.set_input("x", x);
  plan.set_input("idx", std::span<const int32_t>(idx));
  plan.run();
  const std::vector<float> want = {13, 0, 23, 13, 113, 100, 123, 113};
  EXPECT_EQ(plan.output("y"), want);
}

}  // namespace
}  // namespace pvn3d::test
