// gather_votes against its reference, with and without offsets, with empty slots.
#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "kernels/gather_votes.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct GatherCase {
  int64_t n, batches;
  bool offsets;
  int64_t used;  // slots with a point; the rest are -1
  std::string name() const {
    return "gather_votes_N" + std::to_string(n) + "_B" + std::to_string(batches) +
           (offsets ? "" : "_nooffsets") + "_used" + std::to_string(used);
  }
};

void PrintTo(const GatherCase& c, std::ostream* os) {
  *os << c.name();
}

class GatherConformance : public DeviceTest, public ::testing::WithParamInterface<GatherCase> {};

TEST_P(GatherConformance, MatchesReference) {
  const GatherCase& c = GetParam();
  const auto xyz = random_uniform(3 * c.n, c.name() + "xyz");
  const auto off = random_uniform(3 * c.batches * c.n, c.name() + "off", -0.2f, 0.2f);
  std::vector<int32_t> order(c.n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  std::fill(order.begin() + c.used, order.end(), -1);

  Graph g;
  TensorId x = g.input("xyz", f32({3, c.n}));
  std::optional<TensorId> o;
  if (c.offsets) o = g.input("off", f32({3 * c.batches, c.n}));
  g.output("votes", kernels::add_gather_votes(g, "gather", x, o, g.input("order", i32({c.n}))));
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  if (c.offsets) plan.set_input("off", off);
  plan.set_input("order", order);
  plan.run();
  const auto want = kernels::gather_votes_reference(
      xyz, c.offsets ? std::span<const float>(off) : std::span<const float>(), order,
      c.offsets ? c.batches : 1);
  PVN3D_EXPECT_CONFORMS(c.name(), plan.output("votes"), want);
}

INSTANTIATE_TEST_SUITE_P(table, GatherConformance,
                         ::testing::Values(GatherCase{1, 1, true, 1}, GatherCase{17, 1, true, 9},
                                           GatherCase{129, 8, true, 129},
                                           GatherCase{1000, 8, true, 0},
                                           GatherCase{513, 1, false, 300}),
                         [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace pvn3d::test
