// mean_shift against mean_shift_reference: modes and converged seeds within the conformance
// tolerance, densities and inliers exactly, iteration counts within one (a last shift that lands
// within rounding of the tolerance may stop one side an iteration earlier, moving nothing by more
// than the tolerance). Problems: Gaussian clusters of different spreads, outliers, two clusters
// in one problem, empty problems, a single vote, identical votes, group boundaries inside a
// block of seeds, several batches, the full grid and a tiny one, an iteration cap.
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// mean_shift_init, mean_shift_step, mean_shift_densest, mean_shift_select, mean_shift_modes and
// mean_shift_inliers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kernels/mean_shift.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using kernels::MeanShiftOptions;

enum class VoteShape { kCluster, kTwoClusters, kIdentical, kUniform };

struct Problem {
  int count;
  VoteShape shape;
  float sigma;     // spread of a cluster (metres)
  float outliers;  // fraction of votes uniform in a 1 m cube
};

struct MeanShiftCase {
  std::string tag;
  int64_t n;  // slots per batch (>= the sum of the counts)
  int64_t batches;
  std::vector<Problem> problems;
  uint32_t max_workgroups = 0;
  int max_iterations = 300;
  kernels::MeanShiftSeeds seeds = kernels::MeanShiftSeeds::kAll;
  std::string name() const {
    return "mean_shift_" + tag + "_N" + std::to_string(n) + "_B" + std::to_string(batches) + "_" +
           (max_workgroups ? "wg" + std::to_string(max_workgroups) : "grid") +
           (seeds == kernels::MeanShiftSeeds::kDensest ? "_densest" : "");
  }
};

void PrintTo(const MeanShiftCase& c, std::ostream* os) {
  *os << c.name();
}

struct Votes {
  std::vector<float> votes;  // [B, N, 4]
  std::vector<int32_t> offsets, slot_group;
};

Votes make_votes(const MeanShiftCase& c) {
  // The data depends on the problems, not on the schedule: every schedule must give the same.
  const std::string data_tag = c.tag + std::to_string(c.n) + "_" + std::to_string(c.batches);
  std::seed_seq seq(data_tag.begin(), data_tag.end());
  std::mt19937 rng(seq);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(-0.5f, 0.5f);
  Votes v;
  v.votes.assign(c.batches * c.n * 4, 0.0f);
  v.slot_group.assign(c.n, -1);
  int32_t slot = 0;
  for (size_t g = 0; g < c.problems.size(); ++g) {
    v.offsets.push_back(slot);
    for (int k = 0; k < c.problems[g].count; ++k)
      v.slot_group[slot + k] = static_cast<int32_t>(g);
    slot += c.problems[g].count;
  }
  v.offsets.push_back(slot);
  for (int64_t b = 0; b < c.batches; ++b) {
    for (size_t g = 0; g < c.problems.size(); ++g) {
      const Problem& p = c.problems[g];
      const float centre[3] = {uniform(rng), uniform(rng), 1.0f + uniform(rng)};
      const float second[3] = {centre[0] + 0.3f, centre[1], centre[2]};
      for (int k = 0; k < p.count; ++k) {
        float* out = &v.votes[(b * c.n + v.offsets[g] + k) * 4];
        const float* at = p.shape == VoteShape::kTwoClusters && k % 3 == 0 ? second : centre;
        const bool outlier = uniform(rng) + 0.5f < p.outliers;
        for (int d = 0; d < 3; ++d) {
          if (p.shape == VoteShape::kIdentical)
            out[d] = centre[d];
          else if (p.shape == VoteShape::kUniform || outlier)
            out[d] = centre[d] + uniform(rng);
          else
            out[d] = at[d] + p.sigma * normal(rng);
        }
        out[3] = 1.0f;
      }
    }
  }
  return v;
}

class MeanShiftConformance : public DeviceTest,
                             public ::testing::WithParamInterface<MeanShiftCase> {};

TEST_P(MeanShiftConformance, MatchesReference) {
  const MeanShiftCase& c = GetParam();
  const Votes v = make_votes(c);
  const int64_t groups = static_cast<int64_t>(c.problems.size());
  MeanShiftOptions opt;
  opt.max_workgroups = c.max_workgroups;
  opt.max_iterations = c.max_iterations;
  opt.seeds = c.seeds;

  Graph g;
  auto ms = kernels::add_mean_shift(g, "ms", g.input("votes", f32({c.batches, c.n, 4})),
                                    g.input("offsets", i32({groups + 1})),
                                    g.input("slot_group", i32({c.n})), opt);
  g.output("modes", ms.modes);
  g.output("seeds", ms.seeds);
  g.output("density", ms.density);
  g.output("inliers", ms.inliers);
  g.output("state", ms.state);
  Plan plan(ctx(), g);
  plan.set_input("votes", v.votes);
  plan.set_input("offsets", v.offsets);
  plan.set_input("slot_group", v.slot_group);
  plan.run();

  const auto want = kernels::mean_shift_reference(v.votes, c.batches, c.n, v.offsets, opt);
  PVN3D_EXPECT_CONFORMS(c.name() + ".modes", plan.output("modes"), want.modes);
  PVN3D_EXPECT_CONFORMS(c.name() + ".seeds", plan.output("seeds"), want.seeds);
  PVN3D_EXPECT_EXACT(c.name() + ".density", output_i32(plan, "density"), want.density);
  PVN3D_EXPECT_EXACT(c.name() + ".inliers", output_i32(plan, "inliers"), want.inliers);
  const auto state = output_i32(plan, "state");
  for (int64_t q = 0; q < c.batches * groups; ++q) {
    const int got = state[q * kernels::kMeanShiftStateWords + kernels::kMeanShiftIterationsWord];
    EXPECT_NEAR(got, want.iterations[q], 1) << c.name() << " problem " << q;
  }
}

constexpr kernels::MeanShiftSeeds kDensest = kernels::MeanShiftSeeds::kDensest;
const std::vector<Problem> kLarge = {{6001, VoteShape::kCluster, 0.02f, 0.1f},
                                     {4998, VoteShape::kTwoClusters, 0.01f, 0.1f}};
const Problem kTight{200, VoteShape::kCluster, 0.01f, 0.0f};
const Problem kWide{311, VoteShape::kCluster, 0.02f, 0.15f};
const Problem kNone{0, VoteShape::kCluster, 0.0f, 0.0f};
const std::vector<Problem> kClasses = {kNone,
                                       {300, VoteShape::kCluster, 0.02f, 0.1f},
                                       {1, VoteShape::kCluster, 0.0f, 0.0f},
                                       {450, VoteShape::kCluster, 0.005f, 0.0f},
                                       kNone,
                                       {240, VoteShape::kTwoClusters, 0.01f, 0.1f}};

INSTANTIATE_TEST_SUITE_P(
    table, MeanShiftConformance,
    ::testing::Values(
        MeanShiftCase{"one_vote", 1, 1, {{1, VoteShape::kCluster, 0.01f, 0.0f}}},
        MeanShiftCase{"identical", 37, 1, {{37, VoteShape::kIdentical, 0.0f, 0.0f}}},
        MeanShiftCase{"empty_groups", 17, 1, {kNone, {9, VoteShape::kCluster, 0.02f, 0}, kNone}},
        MeanShiftCase{"all_empty", 33, 2, {kNone, kNone}},
        MeanShiftCase{"outliers", 501, 1, {{480, VoteShape::kCluster, 0.015f, 0.2f}}},
        MeanShiftCase{"two_clusters", 301, 1, {{300, VoteShape::kTwoClusters, 0.01f, 0.05f}}},
        MeanShiftCase{"uniform", 129, 1, {{129, VoteShape::kUniform, 0.0f, 0.0f}}},
        // Group boundaries inside blocks of 4 slots: counts 1, 3, 5, 6.
        MeanShiftCase{"odd_counts",
                      19,
                      1,
                      {{1, VoteShape::kCluster, 0.01f, 0},
                       {3, VoteShape::kCluster, 0.01f, 0},
                       {5, VoteShape::kTwoClusters, 0.01f, 0},
                       {6, VoteShape::kUniform, 0, 0}}},
        MeanShiftCase{"classes", 1000, 1, kClasses},
        MeanShiftCase{"keypoints", 517, 8, {kNone, kTight, kWide}},
        // Few workgroups: every invocation walks many blocks.
        MeanShiftCase{"classes", 1000, 1, kClasses, 1},
        MeanShiftCase{"keypoints", 517, 8, {kNone, kTight, kWide}, 3},
        MeanShiftCase{"capped", 200, 1, {{200, VoteShape::kUniform, 0, 0}}, 0, 3},
        // Only the densest seed moves.
        MeanShiftCase{"one_vote", 1, 1, {{1, VoteShape::kCluster, 0.01f, 0.0f}}, 0, 300, kDensest},
        MeanShiftCase{
            "identical", 37, 1, {{37, VoteShape::kIdentical, 0.0f, 0.0f}}, 0, 300, kDensest},
        MeanShiftCase{"classes", 1000, 1, kClasses, 0, 300, kDensest},
        MeanShiftCase{"keypoints", 517, 8, {kNone, kTight, kWide}, 0, 300, kDensest},
        MeanShiftCase{
            "uniform", 129, 1, {{129, VoteShape::kUniform, 0.0f, 0.0f}}, 0, 300, kDensest},
        // Full-size problems (a PVN3D object has ~1-6k points): every loop of an invocation
        // within lavapipe's budget, on the CPU grid and on a small one.
        MeanShiftCase{"large", 11001, 1, kLarge, 0, 300, kDensest},
        MeanShiftCase{"large", 11001, 1, kLarge, 2, 300, kDensest},
        // The largest the op accepts (49152 slots): four 12000-vote problems and 1152 slots of
        // none; the loop budget's worst case for the select and densest shaders
        // (docs/developing.md, "The loop budget").
        MeanShiftCase{"largest",
                      49152,
                      1,
                      {{12000, VoteShape::kCluster, 0.02f, 0.1f},
                       {12000, VoteShape::kTwoClusters, 0.01f, 0.2f},
                       {12000, VoteShape::kCluster, 0.005f, 0.0f},
                       {12000, VoteShape::kUniform, 0.0f, 0.0f}},
                      0,
                      300,
                      kDensest}),
    [](const auto& info) { return info.param.name(); });

// What kDensest costs in accuracy: its modes against PVN3D's rule on the same votes (CPU
// references of both), PVN3D-like clusters with noise and outliers.
TEST(MeanShift, DensestSeedModesStayWithinMicrometresOfTheOfficialRule) {
  MeanShiftCase c{"deviation",
                  2000,
                  2,
                  {kNone,
                   kWide,
                   {700, VoteShape::kCluster, 0.01f, 0.1f},
                   {800, VoteShape::kTwoClusters, 0.015f, 0.15f}}};
  const Votes v = make_votes(c);
  MeanShiftOptions all, densest;
  densest.seeds = kernels::MeanShiftSeeds::kDensest;
  const auto a = kernels::mean_shift_reference(v.votes, c.batches, c.n, v.offsets, all);
  const auto d = kernels::mean_shift_reference(v.votes, c.batches, c.n, v.offsets, densest);
  double worst = 0;
  for (size_t q = 0; q < a.modes.size() / 4; ++q) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += std::pow(double(a.modes[q * 4 + k]) - d.modes[q * 4 + k], 2);
    worst = std::max(worst, std::sqrt(d2));
  }
  std::printf("[mean_shift] densest-seed modes vs all seeds: at most %.2e m apart\n", worst);
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(a.inliers, d.inliers);
}

TEST_F(DeviceTest, MeanShiftRejectsTooManySlots) {
  Graph g;
  kernels::add_mean_shift(g, "ms", g.input("votes", f32({1, 70000, 4})),
                          g.input("offsets", i32({2})), g.input("slot_group", i32({70000})));
  EXPECT_THROW(g.infer_all(), GraphError);
}

}  // namespace
}  // namespace pvn3d::test
