// group_by_label against its reference: every output exactly, on label sets with empty groups,
// labels outside [min_label, groups) that must be left out, one point, and the full N.
#include <gtest/gtest.h>

#include <random>

#include "kernels/group_by_label.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

std::string signed_name(int32_t v) {
  return v < 0 ? "m" + std::to_string(-v) : std::to_string(v);
}

struct GroupCase {
  int64_t n, groups;
  int32_t min_label;
  int32_t label_lo, label_hi;  // labels drawn uniformly from [lo, hi]
  std::string name() const {
    return "group_by_label_N" + std::to_string(n) + "_G" + std::to_string(groups) + "_min" +
           std::to_string(min_label) + "_labels" + signed_name(label_lo) + "to" +
           signed_name(label_hi);
  }
};

void PrintTo(const GroupCase& c, std::ostream* os) {
  *os << c.name();
}

class GroupConformance : public DeviceTest, public ::testing::WithParamInterface<GroupCase> {};

TEST_P(GroupConformance, MatchesReference) {
  const GroupCase& c = GetParam();
  std::mt19937 rng(static_cast<uint32_t>(c.n * 31 + c.groups));
  std::uniform_int_distribution<int32_t> pick(c.label_lo, c.label_hi);
  std::vector<int32_t> labels(c.n);
  for (int32_t& l : labels)
    l = pick(rng);

  Graph g;
  auto gr =
      kernels::add_group_by_label(g, "group", g.input("labels", i32({c.n})), c.groups, c.min_label);
  g.output("order", gr.order);
  g.output("offsets", gr.offsets);
  g.output("slot_of", gr.slot_of);
  g.output("slot_group", gr.slot_group);
  Plan plan(ctx(), g);
  plan.set_input("labels", labels);
  plan.run();
  const auto want = kernels::group_by_label_reference(labels, c.groups, c.min_label);
  PVN3D_EXPECT_EXACT(c.name() + ".order", output_i32(plan, "order"), want.order);
  PVN3D_EXPECT_EXACT(c.name() + ".offsets", output_i32(plan, "offsets"), want.offsets);
  PVN3D_EXPECT_EXACT(c.name() + ".slot_of", output_i32(plan, "slot_of"), want.slot_of);
  PVN3D_EXPECT_EXACT(c.name() + ".slot_group", output_i32(plan, "slot_group"), want.slot_group);
}

INSTANTIATE_TEST_SUITE_P(table, GroupConformance,
                         ::testing::Values(GroupCase{1, 1, 0, 0, 0}, GroupCase{1, 4, 1, 0, 0},
                                           GroupCase{17, 3, 1, -1, 3}, GroupCase{300, 22, 1, 0, 2},
                                           GroupCase{513, 5, 0, -2, 6},
                                           GroupCase{1000, 88, 0, -1, 87},
                                           GroupCase{12288, 22, 1, 0, 21}),
                         [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace pvn3d::test
