// broadcast_points against broadcast_points_reference: [C, 1] repeated over N points (DenseFusion's
// global feature) and [C, N] copied.
#include <gtest/gtest.h>

#include "kernels/broadcast_points.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct BroadcastCase {
  int64_t channels, n;
  std::string name(const char* op) const {
    return std::string(op) + "_C" + std::to_string(channels) + "_N" + std::to_string(n);
  }
};

void PrintTo(const BroadcastCase& c, std::ostream* os) {
  *os << c.name("broadcast_points");
}

class BroadcastPointsConformance : public DeviceTest,
                                   public ::testing::WithParamInterface<BroadcastCase> {};

TEST_P(BroadcastPointsConformance, RepeatsAndCopies) {
  const BroadcastCase& c = GetParam();
  for (int64_t cols : c.n == 1 ? std::vector<int64_t>{1} : std::vector<int64_t>{1, c.n}) {
    const auto x = random_uniform(static_cast<size_t>(c.channels * cols), c.name("bc"));
    Graph g;
    g.output("y",
             kernels::add_broadcast_points(g, "bc", g.input("x", f32({c.channels, cols})), c.n));
    PVN3D_EXPECT_CONFORMS(c.name(cols == 1 ? "broadcast_points" : "broadcast_points_copy"),
                          run_graph(ctx(), g, {{"x", x}}, "y"),
                          kernels::broadcast_points_reference(x, c.channels, cols, c.n));
  }
}

INSTANTIATE_TEST_SUITE_P(table, BroadcastPointsConformance,
                         ::testing::Values(BroadcastCase{1, 1}, BroadcastCase{3, 17},
                                           BroadcastCase{17, 129}, BroadcastCase{64, 1000},
                                           BroadcastCase{5, 12288}, BroadcastCase{1024, 3}),
                         [](const auto& info) { return info.param.name("broadcast_points"); });

}  // namespace
}  // namespace pvn3d::test
