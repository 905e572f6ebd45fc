// mean_points (DenseFusion's global average over the points) against mean_points_reference, and
// followed by broadcast_points into the slice of a concatenation, as DenseFusion uses it.
#include <gtest/gtest.h>

#include "kernels/broadcast_points.h"
#include "kernels/mean_points.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct PointsCase {
  int64_t channels, n;
  std::string name(const char* op) const {
    return std::string(op) + "_C" + std::to_string(channels) + "_N" + std::to_string(n);
  }
};

void PrintTo(const PointsCase& c, std::ostream* os) {
  *os << c.name("points");
}

class MeanPointsConformance : public DeviceTest,
                              public ::testing::WithParamInterface<PointsCase> {};

TEST_P(MeanPointsConformance, MatchesReference) {
  const PointsCase& c = GetParam();
  // Positive with an offset, like post-ReLU features: a mean that drops a share shows.
  const auto x = random_uniform(static_cast<size_t>(c.channels * c.n), c.name("mean"), 0.0f, 5.0f);
  Graph g;
  g.output("y", kernels::add_mean_points(g, "mean", g.input("x", f32({c.channels, c.n}))));
  PVN3D_EXPECT_CONFORMS(c.name("mean_points"), run_graph(ctx(), g, {{"x", x}}, "y"),
                        kernels::mean_points_reference(x, c.channels, c.n));
}

INSTANTIATE_TEST_SUITE_P(table, MeanPointsConformance,
                         ::testing::Values(PointsCase{1, 1}, PointsCase{3, 17}, PointsCase{17, 129},
                                           PointsCase{64, 1000}, PointsCase{5, 12288},
                                           PointsCase{1024, 3}),
                         [](const auto& info) { return info.param.name("mean_points"); });

TEST_F(DeviceTest, MeanThenBroadcastIntoTheLastRowsOfAConcatenation) {
  const int64_t c = 32, n = 100;
  const auto x = random_uniform(c * n, "mean_bc", 0.0f, 3.0f);
  Graph g;
  TensorId cat = g.tensor("cat", f32({c + 12, n}));
  TensorId tail = g.view("cat.global", cat, 12 * n, f32({c, n}));
  TensorId mean = kernels::add_mean_points(g, "mean", g.input("x", f32({c, n})));
  kernels::add_broadcast_points(g, "bc", mean, n, tail);
  g.output("tail", tail);
  const auto m = kernels::mean_points_reference(x, c, n);
  PVN3D_EXPECT_CONFORMS("mean_points_broadcast_into_slice", run_graph(ctx(), g, {{"x", x}}, "tail"),
                        kernels::broadcast_points_reference(m, c, 1, n));
}

}  // namespace
}  // namespace pvn3d::test
