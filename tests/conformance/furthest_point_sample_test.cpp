// furthest_point_sample (shaders furthest_point_sample, furthest_point_sample_subgroup and
// furthest_point_sample_step) against furthest_point_sample_reference: indices and picked
// coordinates compared exactly, on random, degenerate and tie-heavy clouds, N not a multiple of
// any workgroup size, npoint above the number of usable points, resumption across dispatches.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "kernels/furthest_point_sample.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {
namespace {

using kernels::FpsOptions;
using kernels::FpsVariant;

enum class Cloud {
  kRandom,
  kIdentical,   // every point the same: every pick is 0
  kOrigin,      // every 4th point (index 0 too) at the origin, plus the 1e-3 boundary
  kAllSkipped,  // every |p|^2 <= 1e-3: every pick is 0
  kLattice,     // exact distances, many ties
  kWrapped,     // 7 distinct points repeated: npoint exceeds the usable points
};

const char* cloud_name(Cloud c) {
  switch (c) {
    case Cloud::kRandom:
      return "random";
    case Cloud::kIdentical:
      return "identical";
    case Cloud::kOrigin:
      return "origin";
    case Cloud::kAllSkipped:
      return "allskipped";
    case Cloud::kLattice:
      return "lattice";
    case Cloud::kWrapped:
      return "wrapped";
  }
  return "?";
}

// (x, y) with x*x + y*y == target in float arithmetic, found by searching near sqrt(target).
std::array<float, 2> point_with_magnitude(float target) {
  float x = std::sqrt(target * 0.9f);
  for (int i = 0; i < 4000; ++i, x = std::nextafter(x, 1.0f)) {
    const float xx = x * x;
    if (!(xx < target)) break;
    float y = std::sqrt(target - xx);
    for (int u = 0; u < 64; ++u)
      y = std::nextafter(y, 0.0f);
    for (int u = 0; u < 128; ++u, y = std::nextafter(y, 1.0f))
      if (xx + y * y == target) return {x, y};
  }
  ADD_FAILURE() << "no float point with magnitude " << target;
  return {0, 0};
}

std::vector<float> make_cloud(Cloud c, int64_t n, const std::string& tag) {
  switch (c) {
    case Cloud::kRandom:
      return random_cloud(n, tag);
    case Cloud::kIdentical:
      return identical_cloud(n, 0.1f, -0.05f, 0.6f);
    case Cloud::kOrigin: {
      std::vector<float> xyz = random_cloud(n, tag);
      for (int64_t i = 0; i < n; i += 4)
        xyz[i] = xyz[n + i] = xyz[2 * n + i] = 0.0f;
      // float(1e-3) is above the official double 1e-3: a point of exactly that magnitude is
      // usable, one ulp less is skipped.
      const float at = 1e-3f;
      const float below = std::nextafter(at, 0.0f);
      for (auto [index, target] : {std::pair<int64_t, float>{n / 2 | 1, at}, {n / 3 | 1, below}}) {
        if (index >= n) continue;
        const auto p = point_with_magnitude(target);
        xyz[index] = p[0];
        xyz[n + index] = p[1];
        xyz[2 * n + index] = 0.0f;
      }
      return xyz;
    }
    case Cloud::kAllSkipped:
      return random_cloud(n, tag, 0.015f, 0.0f, 0.0f, 0.0f);
    case Cloud::kLattice:
      return lattice_cloud(n);
    case Cloud::kWrapped:
      return wrapped_cloud(n, 7, tag);
  }
  return {};
}

struct FpsCase {
  Cloud cloud;
  int64_t n, npoint;
  FpsOptions options;

  std::string name() const {
    std::string s = std::string("furthest_point_sample_") +
                    kernels::fps_variant_name(options.variant) + "_" + cloud_name(cloud) + "_N" +
                    std::to_string(n) + "_P" + std::to_string(npoint);
    if (options.local) s += "_L" + std::to_string(options.local);
    if (options.groups) s += "_G" + std::to_string(options.groups);
    if (options.picks_per_dispatch) s += "_chunk" + std::to_string(options.picks_per_dispatch);
    return s;
  }
};

void PrintTo(const FpsCase& c, std::ostream* os) {
  *os << c.name();
}

std::vector<FpsCase> cases() {
  const FpsOptions loop{FpsVariant::kLoop, 0, 0, 0};
  const FpsOptions step{FpsVariant::kStep, 0, 0, 0};
  const FpsOptions subgroup{FpsVariant::kSubgroup, 0, 0, 0};
  std::vector<FpsCase> all;
  for (const FpsOptions& o : {loop, step, subgroup}) {
    for (FpsCase c : std::vector<FpsCase>{
             {Cloud::kRandom, 1, 1, {}},
             {Cloud::kRandom, 3, 8, {}},  // npoint > N
             {Cloud::kRandom, 17, 5, {}},
             {Cloud::kRandom, 129, 64, {}},
             {Cloud::kRandom, 1000, 300, {}},
             {Cloud::kRandom, 2053, 200, {}},
             {Cloud::kIdentical, 100, 10, {}},
             {Cloud::kOrigin, 515, 200, {}},
             {Cloud::kAllSkipped, 37, 6, {}},
             {Cloud::kLattice, 250, 120, {}},
             {Cloud::kWrapped, 40, 20, {}},
         }) {
      c.options = o;
      all.push_back(c);
    }
  }
  // Other workgroup shapes: the GPU default (a 4-level tree), an odd one, 8 lanes; a loop that
  // resumes across dispatches; step with an odd number of workgroups.
  all.push_back({Cloud::kRandom, 3001, 150, {FpsVariant::kLoop, 1024, 0, 0}});
  all.push_back({Cloud::kLattice, 250, 120, {FpsVariant::kLoop, 1024, 0, 0}});
  all.push_back({Cloud::kRandom, 1000, 100, {FpsVariant::kLoop, 40, 0, 0}});
  all.push_back({Cloud::kOrigin, 515, 60, {FpsVariant::kLoop, 8, 0, 0}});
  all.push_back({Cloud::kRandom, 777, 100, {FpsVariant::kLoop, 0, 0, 7}});
  all.push_back({Cloud::kWrapped, 40, 20, {FpsVariant::kLoop, 0, 0, 3}});
  // The subgroup variant: npoint = N, shapes round and odd, workgroups that are not a multiple
  // of the subgroup size or smaller than one (partial subgroups: lavapipe's are 8 wide, GPUs'
  // 32 to 128), the GPU default of 1024 invocations (128 subgroups of 8 on lavapipe, so the
  // final reduction loops over several chunks), resumption after 1, 3 and 7 picks.
  const auto sub = [](uint32_t local, uint32_t chunk) {
    return FpsOptions{FpsVariant::kSubgroup, local, 0, chunk};
  };
  all.push_back({Cloud::kRandom, 64, 64, sub(0, 0)});
  all.push_back({Cloud::kRandom, 1024, 1024, sub(0, 0)});
  all.push_back({Cloud::kRandom, 333, 333, sub(0, 0)});
  all.push_back({Cloud::kLattice, 512, 512, sub(0, 0)});
  all.push_back({Cloud::kRandom, 12288, 1, sub(0, 0)});
  all.push_back({Cloud::kRandom, 3001, 150, sub(1024, 0)});
  all.push_back({Cloud::kLattice, 250, 120, sub(1024, 0)});
  all.push_back({Cloud::kRandom, 1000, 100, sub(40, 0)});
  all.push_back({Cloud::kLattice, 301, 301, sub(12, 0)});
  all.push_back({Cloud::kOrigin, 515, 60, sub(4, 0)});
  all.push_back({Cloud::kOrigin, 150, 60, sub(1, 0)});
  all.push_back({Cloud::kIdentical, 100, 100, sub(12, 0)});
  all.push_back({Cloud::kAllSkipped, 129, 20, sub(40, 0)});
  all.push_back({Cloud::kAllSkipped, 37, 6, sub(0, 1)});
  all.push_back({Cloud::kRandom, 777, 100, sub(0, 7)});
  all.push_back({Cloud::kLattice, 250, 120, sub(36, 7)});
  all.push_back({Cloud::kWrapped, 40, 20, sub(0, 3)});
  all.push_back({Cloud::kWrapped, 45, 45, sub(20, 1)});
  all.push_back({Cloud::kRandom, 1000, 100, {FpsVariant::kStep, 16, 3, 0}});
  all.push_back({Cloud::kLattice, 250, 120, {FpsVariant::kStep, 8, 5, 0}});
  return all;
}

class FpsConformance : public DeviceTest, public ::testing::WithParamInterface<FpsCase> {};

TEST_P(FpsConformance, MatchesReferenceExactly) {
  const FpsCase& c = GetParam();
  const std::vector<float> xyz = make_cloud(c.cloud, c.n, c.name());
  Graph g;
  TensorId x = g.input("xyz", f32({3, c.n}));
  kernels::FpsResult r = kernels::add_furthest_point_sample(g, "fps", x, c.npoint, c.options);
  g.output("idx", r.idx);
  g.output("centres", r.centres);
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  plan.run();
  const std::vector<int32_t> got = read_i32(plan, "idx");
  const std::vector<float> got_centres = plan.output("centres");

  const kernels::FpsReference want = kernels::furthest_point_sample_reference(xyz, c.n, c.npoint);
  const std::string diff = index_diff(got, want.idx);
  std::printf("[conformance] %-60s indices %s\n", c.name().c_str(), diff.c_str());
  EXPECT_EQ(got, want.idx) << diff;
  EXPECT_EQ(got_centres, want.centres);
}

INSTANTIATE_TEST_SUITE_P(table, FpsConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

// The reference itself, on clouds whose answer is known by hand.
TEST(FpsReference, DegenerateCloudsPickIndexZero) {
  const auto identical = identical_cloud(9, 0.2f, 0.1f, 0.7f);
  EXPECT_EQ(kernels::furthest_point_sample_reference(identical, 9, 4).idx,
            (std::vector<int32_t>{0, 0, 0, 0}));
  const auto skipped = identical_cloud(5, 0.01f, 0.0f, 0.0f);
  EXPECT_EQ(kernels::furthest_point_sample_reference(skipped, 5, 3).idx,
            (std::vector<int32_t>{0, 0, 0}));
}

TEST(FpsReference, TiesGoToTheLowestIndexAndSkippedPointsAreNeverPicked) {
  // On the x axis: index 0 at the origin (skipped, but the first pick), then x = 1, -1, 1, 2, -1.
  // Pick 1: distances to the origin 1, 1, 1, 4, 1 -> index 4. Pick 2: min over {0, 2} gives
  // 1, 1, 1, 0, 1 -> the tie goes to index 1. Pick 3: index 1 and its duplicate 3 drop to 0;
  // indices 2 and 5 (x = -1) tie at 1 -> index 2. Now every usable distance is 0 (5 duplicates
  // 2), so picks 4 and 5 are the lowest usable index, 1 (index 0 is skipped).
  const std::vector<float> xyz = {0, 1, -1, 1, 2, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(kernels::furthest_point_sample_reference(xyz, 6, 6).idx,
            (std::vector<int32_t>{0, 4, 1, 2, 1, 1}));
}

}  // namespace
}  // namespace pvn3d::test
