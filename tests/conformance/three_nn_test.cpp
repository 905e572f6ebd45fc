// three_nn against three_nn_reference: indices and squared distances exactly, weights within the
// conformance tolerance; fewer than three known points (empty slots), duplicate known points
// (ties keep the lower index), unknown points that coincide with known ones.
#include <gtest/gtest.h>

#include "kernels/three_nn.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

enum class Known { kRandom, kDuplicated, kSubsetOfUnknown };

struct NnCase {
  int64_t n, m;
  Known known;
  std::string name() const {
    const char* k = known == Known::kRandom       ? "random"
                    : known == Known::kDuplicated ? "duplicated"
                                                  : "subset";
    return std::string("three_nn_") + k + "_n" + std::to_string(n) + "_m" + std::to_string(m);
  }
};

void PrintTo(const NnCase& c, std::ostream* os) {
  *os << c.name();
}

class ThreeNnConformance : public DeviceTest, public ::testing::WithParamInterface<NnCase> {};

TEST_P(ThreeNnConformance, MatchesReference) {
  const NnCase& c = GetParam();
  const auto unknown = random_cloud(c.n, c.name() + "u");
  std::vector<float> known;
  if (c.known == Known::kRandom) known = random_cloud(c.m, c.name() + "k");
  if (c.known == Known::kDuplicated)
    known = wrapped_cloud(c.m, std::max<int64_t>(1, c.m / 3), c.name());
  if (c.known == Known::kSubsetOfUnknown) {
    // Every known point is one of the unknown points: distance 0, weight ~1.
    known.resize(static_cast<size_t>(3 * c.m));
    for (int64_t k = 0; k < c.m; ++k)
      for (int64_t r = 0; r < 3; ++r)
        known[r * c.m + k] = unknown[r * c.n + (k * c.n) / c.m];
  }
  Graph g;
  TensorId u = g.input("unknown", f32({3, c.n}));
  TensorId k = g.input("known", f32({3, c.m}));
  kernels::ThreeNnResult r = kernels::add_three_nn(g, "nn", u, k);
  g.output("idx", r.idx);
  g.output("dist2", r.dist2);
  g.output("weight", r.weight);
  Plan plan(ctx(), g);
  plan.set_input("unknown", unknown);
  plan.set_input("known", known);
  plan.run();
  const auto want = kernels::three_nn_reference(unknown, c.n, known, c.m);
  const auto idx = read_i32(plan, "idx");
  const std::string diff = index_diff(idx, want.idx);
  std::printf("[conformance] %-60s indices %s\n", c.name().c_str(), diff.c_str());
  EXPECT_EQ(idx, want.idx) << diff;
  EXPECT_EQ(plan.output("dist2"), want.dist2);  // identical float arithmetic, +inf included
  PVN3D_EXPECT_CONFORMS(c.name() + "_weight", plan.output("weight"), want.weight);
}

INSTANTIATE_TEST_SUITE_P(
    table, ThreeNnConformance,
    ::testing::Values(NnCase{1, 1, Known::kRandom}, NnCase{17, 2, Known::kRandom},
                      NnCase{5, 3, Known::kRandom}, NnCase{1000, 129, Known::kRandom},
                      NnCase{2053, 512, Known::kRandom}, NnCase{300, 30, Known::kDuplicated},
                      NnCase{129, 16, Known::kSubsetOfUnknown}),
    [](const auto& info) { return info.param.name(); });

TEST(ThreeNnReference, WeightsByHand) {
  // One unknown point at the origin of the x axis (z = 1), known points at x = 1, 2, 4, 8.
  const std::vector<float> unknown = {0, 0, 1};
  const std::vector<float> known = {8, 2, 1, 4, 0, 0, 0, 0, 1, 1, 1, 1};
  const auto r = kernels::three_nn_reference(unknown, 1, known, 4);
  EXPECT_EQ(r.idx, (std::vector<int32_t>{2, 1, 3}));
  EXPECT_EQ(r.dist2, (std::vector<float>{1, 4, 16}));
  // 1/d = 1, 1/2, 1/4 (the 1e-8 is below float resolution here): weights 4/7, 2/7, 1/7.
  EXPECT_NEAR(r.weight[0], 4.0 / 7, 1e-7);
  EXPECT_NEAR(r.weight[1], 2.0 / 7, 1e-7);
  EXPECT_NEAR(r.weight[2], 1.0 / 7, 1e-7);
  // Two known points: the third slot is empty (index 0, +inf, weight 0).
  const auto two = kernels::three_nn_reference(unknown, 1, std::vector<float>{2, 1, 0, 0, 1, 1}, 2);
  EXPECT_EQ(two.idx, (std::vector<int32_t>{1, 0, 0}));
  EXPECT_TRUE(std::isinf(two.dist2[2]));
  EXPECT_EQ(two.weight[2], 0.0f);
  EXPECT_NEAR(two.weight[0], 2.0 / 3, 1e-7);
}

}  // namespace
}  // namespace pvn3d::test
