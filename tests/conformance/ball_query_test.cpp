// ball_query (shaders ball_query, ball_query_subgroup and ball_query_bounds) against
// ball_query_reference, indices compared exactly, for both variants: random clouds with one to
// four radii per scan, fewer neighbours than nsample, only the centre itself, no hit at all,
// identical points, points at the origin, distances exactly at the radius, odd sizes. The block
// bounds are compared with ball_query_bounds_reference.
#include <gtest/gtest.h>

#include <memory>

#include "kernels/ball_query.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

using kernels::BallQueryScale;
using kernels::BallQueryVariant;

enum class Centres {
  kFromCloud,  // every (n / npoint)-th point of the cloud, as FPS centres are points of it
  kFarAway,    // 10 m away: no point is within any radius
};

struct BallCase {
  std::string label;
  int64_t n, npoint;
  std::vector<BallQueryScale> scales;
  Centres centres = Centres::kFromCloud;
  BallQueryVariant variant = BallQueryVariant::kInvocation;

  std::string name() const {
    std::string s = std::string("ball_query_") + kernels::ball_query_variant_name(variant) + "_" +
                    label + "_N" + std::to_string(n) + "_P" + std::to_string(npoint);
    for (const auto& sc : scales)
      s += "_r" + std::to_string(static_cast<int>(sc.radius * 1000 + 0.5f)) + "mm" +
           std::to_string(sc.nsample);
    return s;
  }
};

void PrintTo(const BallCase& c, std::ostream* os) {
  *os << c.name();
}

std::vector<float> cloud_for(const BallCase& c) {
  if (c.label == "identical") return identical_cloud(c.n, 0.05f, 0.02f, 0.7f);
  if (c.label == "lattice") return lattice_cloud(c.n);
  std::vector<float> xyz = random_cloud(c.n, c.name());
  if (c.label == "strips")  // consecutive points close together, like image rows
    for (int64_t i = 0; i < c.n; ++i)
      xyz[c.n + i] = 0.001f * static_cast<float>(i / 37);
  if (c.label == "origin")
    for (int64_t i = 0; i < c.n; i += 3)
      xyz[i] = xyz[c.n + i] = xyz[2 * c.n + i] = 0.0f;
  return xyz;
}

std::vector<float> centres_for(const BallCase& c, const std::vector<float>& xyz) {
  std::vector<float> centres(static_cast<size_t>(3 * c.npoint));
  for (int64_t j = 0; j < c.npoint; ++j) {
    const int64_t k = (j * c.n) / c.npoint;
    for (int64_t r = 0; r < 3; ++r)
      centres[r * c.npoint + j] =
          c.centres == Centres::kFarAway ? 10.0f + static_cast<float>(r) : xyz[r * c.n + k];
  }
  return centres;
}

class BallQueryConformance : public DeviceTest, public ::testing::WithParamInterface<BallCase> {};

TEST_P(BallQueryConformance, MatchesReferenceExactly) {
  const BallCase& c = GetParam();
  const std::vector<float> xyz = cloud_for(c);
  const std::vector<float> centres = centres_for(c, xyz);
  Graph g;
  TensorId x = g.input("xyz", f32({3, c.n}));
  TensorId ct = g.input("centres", f32({3, c.npoint}));
  const auto outs =
      g.add("ball", std::make_shared<kernels::BallQueryOp>(c.scales, c.variant), {x, ct});
  g.output("idx", outs[0]);
  g.output("bounds", outs[1]);
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  plan.set_input("centres", centres);
  plan.run();
  const std::vector<int32_t> got = read_i32(plan, "idx");
  const std::vector<int32_t> want =
      kernels::ball_query_reference(xyz, c.n, centres, c.npoint, c.scales);
  const std::string diff = index_diff(got, want);
  std::printf("[conformance] %-60s indices %s\n", c.name().c_str(), diff.c_str());
  EXPECT_EQ(got, want) << diff;
  // ball_query_bounds: the block boxes are copies of coordinates, so they match exactly.
  const bool bounds_equal = plan.output("bounds") == kernels::ball_query_bounds_reference(xyz, c.n);
  std::printf("[conformance] %-60s %s\n",
              ("ball_query_bounds_" + c.label + "_N" + std::to_string(c.n)).c_str(),
              bounds_equal ? "identical" : "DIFFERENT");
  EXPECT_TRUE(bounds_equal);
}

std::vector<BallCase> cases() {
  const std::vector<BallCase> shapes = {
      BallCase{"random", 1, 1, {{0.02f, 1}}},
      BallCase{"random", 17, 3, {{0.1f, 4}}},
      BallCase{"random", 1000, 129, {{0.02f, 8}, {0.05f, 16}}},
      BallCase{"random", 2053, 300, {{0.03f, 16}, {0.05f, 32}}},
      BallCase{"random", 513, 64, {{0.01f, 3}, {0.02f, 5}, {0.04f, 9}, {0.08f, 17}}},
      // Fewer neighbours than nsample: the rest is the first hit.
      BallCase{"random", 300, 50, {{0.01f, 32}}},
      // Only the centre itself is within 1 um.
      BallCase{"random", 400, 40, {{1e-6f, 8}, {1e-6f, 2}}},
      BallCase{"random", 100, 10, {{0.05f, 8}}, Centres::kFarAway},
      BallCase{"identical", 50, 7, {{0.01f, 16}, {0.02f, 64}}},
      BallCase{"origin", 333, 33, {{0.02f, 8}, {0.04f, 16}}},
      // Lattice neighbours at exactly 1/8 m are not inside a radius of 1/8 m (strict test).
      BallCase{"lattice", 125, 25, {{0.125f, 8}, {0.1251f, 8}}},
      // Blocks far apart: most are skipped, a centre's hits lie in one or two.
      BallCase{"strips", 4000, 200, {{0.01f, 16}, {0.03f, 32}}},
  };
  std::vector<BallCase> all;
  for (BallQueryVariant v : {BallQueryVariant::kInvocation, BallQueryVariant::kSubgroup}) {
    for (BallCase c : shapes) {
      c.variant = v;
      all.push_back(c);
    }
  }
  return all;
}

INSTANTIATE_TEST_SUITE_P(table, BallQueryConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

// The reference itself, on a cloud small enough to answer by hand.
TEST(BallQueryReference, FirstHitsInIndexOrderPaddedWithTheFirst) {
  // Points on the x axis at 0.5, 0.6, 0.51, 0.9, 0.52 (y = 0, z = 1); centres at 0.5 and 5.
  const std::vector<float> xyz = {0.5f, 0.6f, 0.51f, 0.9f, 0.52f, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1};
  const std::vector<float> centres = {0.5f, 5.0f, 0, 0, 1, 1};
  const std::vector<BallQueryScale> scales = {{0.05f, 4}, {0.2f, 2}};
  // Radius 0.05: indices 0, 2, 4, then padding with 0. Radius 0.2: 0, 1 (the first two).
  // The far centre finds nothing: zeros.
  EXPECT_EQ(kernels::ball_query_reference(xyz, 5, centres, 2, scales),
            (std::vector<int32_t>{0, 2, 4, 0, 0, 1, 0, 0, 0, 0, 0, 0}));
}

}  // namespace
}  // namespace pvn3d::test
