// reduce_max_groups against reduce_max_groups_reference, alone and writing into a slice of a
// concatenation (how an SA level joins its scales).
#include <gtest/gtest.h>

#include "kernels/reduce_max_groups.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct MaxCase {
  int64_t channels, npoint, nsample;
  std::string name() const {
    return "reduce_max_groups_C" + std::to_string(channels) + "_P" + std::to_string(npoint) + "_S" +
           std::to_string(nsample);
  }
};

void PrintTo(const MaxCase& c, std::ostream* os) {
  *os << c.name();
}

class ReduceMaxConformance : public DeviceTest, public ::testing::WithParamInterface<MaxCase> {};

TEST_P(ReduceMaxConformance, MatchesReference) {
  const MaxCase& c = GetParam();
  // All negative in part of the range: a max that starts from 0 would show.
  const auto x =
      random_uniform(static_cast<size_t>(c.channels * c.npoint * c.nsample), c.name(), -3.0f, 1.0f);
  Graph g;
  TensorId xt = g.input("x", f32({c.channels, c.npoint, c.nsample}));
  g.output("y", kernels::add_reduce_max_groups(g, "max", xt));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS(c.name(), got,
                        kernels::reduce_max_groups_reference(x, c.channels * c.npoint, c.nsample));
}

INSTANTIATE_TEST_SUITE_P(table, ReduceMaxConformance,
                         ::testing::Values(MaxCase{1, 1, 1}, MaxCase{3, 17, 1}, MaxCase{16, 128, 8},
                                           MaxCase{17, 129, 16}, MaxCase{64, 1000, 32},
                                           MaxCase{5, 3, 129}),
                         [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, ReduceMaxGroupsWritesItsSliceOfAConcatenation) {
  // [a; b] with a = max over 8 of x1 (16 channels), b = max over 16 of x2 (32 channels).
  const int64_t npoint = 20;
  const auto x1 = random_uniform(16 * npoint * 8, "slice1", -2.0f, 1.0f);
  const auto x2 = random_uniform(32 * npoint * 16, "slice2", -2.0f, 1.0f);
  Graph g;
  TensorId cat = g.tensor("cat", f32({48, npoint}));
  TensorId a = g.view("cat.a", cat, 0, f32({16, npoint}));
  TensorId b = g.view("cat.b", cat, 16 * npoint, f32({32, npoint}));
  kernels::add_reduce_max_groups(g, "max1", g.input("x1", f32({16, npoint, 8})), a);
  kernels::add_reduce_max_groups(g, "max2", g.input("x2", f32({32, npoint, 16})), b);
  g.output("cat", cat);
  const auto got = run_graph(ctx(), g, {{"x1", x1}, {"x2", x2}}, "cat");
  std::vector<float> want = kernels::reduce_max_groups_reference(x1, 16 * npoint, 8);
  const auto second = kernels::reduce_max_groups_reference(x2, 32 * npoint, 16);
  want.insert(want.end(), second.begin(), second.end());
  PVN3D_EXPECT_CONFORMS("reduce_max_groups_into_slices_48x20", got, want);
}

}  // namespace
}  // namespace pvn3d::test
