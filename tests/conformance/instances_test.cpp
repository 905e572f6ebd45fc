// The instance ops against their references: cluster_instances (single and multi-instance,
// min_votes, classes without seeds), assign_instances (with and without the mask refinement) and
// filter_labels.
#include <gtest/gtest.h>

#include <random>

#include "kernels/assign_instances.h"
#include "kernels/cluster_instances.h"
#include "kernels/filter_labels.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct ClusterCase {
  int per_class, min_votes;
  std::vector<int> counts;  // seeds per class
  int modes;                // distinct converged positions per class
  std::string name() const {
    std::string s = "cluster_instances_P" + std::to_string(per_class) + "_min" +
                    std::to_string(min_votes) + "_modes" + std::to_string(modes) + "_counts";
    for (int c : counts)
      s += "_" + std::to_string(c);
    return s;
  }
};

void PrintTo(const ClusterCase& c, std::ostream* os) {
  *os << c.name();
}

class ClusterConformance : public DeviceTest, public ::testing::WithParamInterface<ClusterCase> {};

TEST_P(ClusterConformance, MatchesReference) {
  const ClusterCase& c = GetParam();
  std::mt19937 rng(static_cast<uint32_t>(c.counts.size() * 131 + c.modes));
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::uniform_int_distribution<int> dens(1, 60), which(0, c.modes - 1);
  std::vector<int32_t> offsets = {0};
  for (int k : c.counts)
    offsets.push_back(offsets.back() + k);
  const int64_t n = std::max<int64_t>(offsets.back() + 5, 1);
  std::vector<float> seeds(n * 4, 0.0f);
  std::vector<int32_t> density(n, 0);
  for (size_t g = 0; g < c.counts.size(); ++g) {
    // Converged seeds sit (almost) on a few positions 0.3 m apart, some modes much smaller.
    std::vector<std::array<float, 3>> at(c.modes);
    for (int m = 0; m < c.modes; ++m)
      at[m] = {0.3f * m + 0.05f * u(rng), u(rng), 1.0f};
    for (int32_t s = offsets[g]; s < offsets[g + 1]; ++s) {
      const int m = (s - offsets[g]) % 7 == 0 ? 0 : which(rng);
      for (int d = 0; d < 3; ++d)
        seeds[s * 4 + d] = at[m][d] + 1e-5f * u(rng);
      seeds[s * 4 + 3] = 1.0f;
      density[s] = dens(rng);
    }
  }
  kernels::ClusterInstancesOptions opt{c.per_class, c.min_votes, 0.08f, 0};
  const int64_t classes = static_cast<int64_t>(c.counts.size());
  Graph g;
  g.output("table", kernels::add_cluster_instances(g, "cluster", g.input("seeds", f32({1, n, 4})),
                                                   g.input("density", i32({1, n})),
                                                   g.input("offsets", i32({classes + 1})), opt));
  Plan plan(ctx(), g);
  plan.set_input("seeds", seeds);
  plan.set_input("density", density);
  plan.set_input("offsets", offsets);
  plan.run();
  PVN3D_EXPECT_CONFORMS(c.name(), plan.output("table"),
                        kernels::cluster_instances_reference(seeds, density, offsets, opt));
}

INSTANTIATE_TEST_SUITE_P(
    table, ClusterConformance,
    ::testing::Values(ClusterCase{1, 1, {0, 1}, 1}, ClusterCase{1, 1, {0, 40, 0, 77}, 3},
                      ClusterCase{4, 1, {0, 40, 0, 77}, 3}, ClusterCase{4, 20, {0, 300, 5, 200}, 3},
                      ClusterCase{2, 10, {0, 200, 150}, 5}, ClusterCase{8, 1, {0, 1000}, 6}),
    [](const auto& info) { return info.param.name(); });

struct AssignCase {
  int64_t n;
  int classes, per_class;
  bool refine;
  std::string name() const {
    return "assign_instances_N" + std::to_string(n) + "_C" + std::to_string(classes) + "_P" +
           std::to_string(per_class) + (refine ? "_refine" : "");
  }
};

void PrintTo(const AssignCase& c, std::ostream* os) {
  *os << c.name();
}

class AssignConformance : public DeviceTest, public ::testing::WithParamInterface<AssignCase> {};

TEST_P(AssignConformance, MatchesReference) {
  const AssignCase& c = GetParam();
  std::mt19937 rng(static_cast<uint32_t>(c.n + c.classes));
  std::uniform_int_distribution<int32_t> label(-1, c.classes);  // some out of range
  std::vector<int32_t> labels(c.n);
  for (auto& l : labels)
    l = label(rng);
  const auto xyz = random_uniform(3 * c.n, c.name() + "xyz", -0.3f, 0.3f);
  const auto off = random_uniform(3 * c.n, c.name() + "off", -0.05f, 0.05f);
  const int64_t rows = int64_t{c.classes} * c.per_class;
  auto table = random_uniform(rows * 8, c.name() + "table", -0.3f, 0.3f);
  for (int64_t m = 0; m < rows; ++m)
    table[m * 8 + 3] = (m % 3 == 1 || m < c.per_class) ? 0.0f : 10.0f;  // some rows empty
  const auto radii = random_uniform(c.classes, c.name() + "radii", 0.02f, 0.2f);

  Graph g;
  TensorId r = g.constant("radii", Shape{c.classes}, radii);
  g.output("assigned", kernels::add_assign_instances(
                           g, "assign", g.input("labels", i32({c.n})),
                           g.input("xyz", f32({3, c.n})), g.input("off", f32({3, c.n})),
                           g.input("table", f32({rows, 8})), r, c.per_class, c.refine));
  Plan plan(ctx(), g);
  plan.set_input("labels", labels);
  plan.set_input("xyz", xyz);
  plan.set_input("off", off);
  plan.set_input("table", table);
  plan.run();
  PVN3D_EXPECT_EXACT(
      c.name(), output_i32(plan, "assigned"),
      kernels::assign_instances_reference(labels, xyz, off, table, radii, c.per_class, c.refine));
}

INSTANTIATE_TEST_SUITE_P(table, AssignConformance,
                         ::testing::Values(AssignCase{1, 2, 1, true}, AssignCase{17, 4, 1, false},
                                           AssignCase{1000, 22, 1, true},
                                           AssignCase{1000, 22, 4, true},
                                           AssignCase{513, 5, 3, false}),
                         [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, FilterLabelsMatchesReference) {
  for (int64_t n : {1, 17, 1000}) {
    std::mt19937 rng(static_cast<uint32_t>(n));
    std::uniform_int_distribution<int32_t> l(-1, 5), s(-1, static_cast<int32_t>(n) - 1), bit(0, 1);
    std::vector<int32_t> labels(n), slot_of(n), inliers(n);
    for (int64_t i = 0; i < n; ++i) {
      labels[i] = l(rng);
      slot_of[i] = s(rng);
      inliers[i] = bit(rng);
    }
    Graph g;
    g.output("kept", kernels::add_filter_labels(g, "filter", g.input("labels", i32({n})),
                                                g.input("slot_of", i32({n})),
                                                g.input("inliers", i32({1, n}))));
    Plan plan(ctx(), g);
    plan.set_input("labels", labels);
    plan.set_input("slot_of", slot_of);
    plan.set_input("inliers", inliers);
    plan.run();
    PVN3D_EXPECT_EXACT("filter_labels_N" + std::to_string(n), output_i32(plan, "kept"),
                       kernels::filter_labels_reference(labels, slot_of, inliers));
  }
}

}  // namespace
}  // namespace pvn3d::test
