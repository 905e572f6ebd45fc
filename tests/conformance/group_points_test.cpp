// group_points against group_points_reference: [relative xyz, features] for one scale's columns
// of a ball-query row, odd sizes, a scale that is not the first, repeated indices.
#include <gtest/gtest.h>

#include <random>

#include "kernels/group_points.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

struct GroupCase {
  int64_t n, channels, npoint, total, offset, nsample;
  std::string name() const {
    return "group_points_N" + std::to_string(n) + "_C" + std::to_string(channels) + "_P" +
           std::to_string(npoint) + "_cols" + std::to_string(offset) + "_" +
           std::to_string(nsample) + "_of" + std::to_string(total);
  }
};

void PrintTo(const GroupCase& c, std::ostream* os) {
  *os << c.name();
}

class GroupPointsConformance : public DeviceTest,
                               public ::testing::WithParamInterface<GroupCase> {};

TEST_P(GroupPointsConformance, MatchesReference) {
  const GroupCase& c = GetParam();
  const auto xyz = random_cloud(c.n, c.name() + "xyz");
  // Features like the network's: colours 0-255 and normals.
  const auto features =
      random_uniform(static_cast<size_t>(c.channels * c.n), c.name() + "f", 0.0f, 255.0f);
  const auto centres = random_cloud(c.npoint, c.name() + "c");
  std::mt19937 rng(static_cast<uint32_t>(c.n * 31 + c.npoint));
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(c.n - 1));
  std::vector<int32_t> idx(static_cast<size_t>(c.npoint * c.total));
  for (int32_t& v : idx)
    v = pick(rng);

  Graph g;
  TensorId x = g.input("xyz", f32({3, c.n}));
  TensorId f = g.input("features", f32({c.channels, c.n}));
  TensorId ct = g.input("centres", f32({3, c.npoint}));
  TensorId it = g.input("idx", i32({c.npoint, c.total}));
  g.output("out", kernels::add_group_points(g, "group", x, f, ct, it, c.offset, c.nsample));
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  plan.set_input("features", features);
  plan.set_input("centres", centres);
  plan.set_input("idx", idx);
  plan.run();
  const auto want = kernels::group_points_reference(xyz, features, c.channels, c.n, centres,
                                                    c.npoint, idx, c.total, c.offset, c.nsample);
  PVN3D_EXPECT_CONFORMS(c.name(), plan.output("out"), want);
}

INSTANTIATE_TEST_SUITE_P(
    table, GroupPointsConformance,
    ::testing::Values(GroupCase{1, 1, 1, 1, 0, 1}, GroupCase{17, 6, 3, 5, 0, 5},
                      GroupCase{1000, 6, 129, 48, 16, 32}, GroupCase{513, 17, 64, 24, 0, 8},
                      GroupCase{300, 96, 100, 48, 16, 32}, GroupCase{129, 3, 1000, 3, 1, 2}),
    [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace pvn3d::test
