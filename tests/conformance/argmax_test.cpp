// argmax against argmax_reference; the logits are rounded to a coarse grid so that ties (which
// must go to the lowest class) occur.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/argmax.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct ArgmaxCase {
  int64_t classes, n;
  std::string name() const {
    return "argmax_C" + std::to_string(classes) + "_N" + std::to_string(n);
  }
};

void PrintTo(const ArgmaxCase& c, std::ostream* os) {
  *os << c.name();
}

class ArgmaxConformance : public DeviceTest, public ::testing::WithParamInterface<ArgmaxCase> {};

TEST_P(ArgmaxConformance, MatchesReference) {
  const ArgmaxCase& c = GetParam();
  auto logits = random_uniform(c.classes * c.n, c.name(), -2.0f, 2.0f);
  for (float& v : logits)
    v = std::round(v * 2.0f) / 2.0f;
  Graph g;
  g.output("labels", kernels::add_argmax(g, "argmax", g.input("logits", f32({c.classes, c.n}))));
  Plan plan(ctx(), g);
  plan.set_input("logits", logits);
  plan.run();
  PVN3D_EXPECT_EXACT(c.name(), output_i32(plan, "labels"),
                     kernels::argmax_reference(logits, c.classes, c.n));
}

INSTANTIATE_TEST_SUITE_P(table, ArgmaxConformance,
                         ::testing::Values(ArgmaxCase{1, 1}, ArgmaxCase{2, 17}, ArgmaxCase{4, 512},
                                           ArgmaxCase{5, 129}, ArgmaxCase{22, 1000},
                                           ArgmaxCase{22, 12288}),
                         [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, ArgmaxRejectsIntegerLogits) {
  Graph g;
  TensorId x = g.input("logits", i32({3, 5}));
  EXPECT_THROW(
      {
        kernels::add_argmax(g, "argmax", x);
        g.infer_all();
      },
      GraphError);
}

}  // namespace
}  // namespace pvn3d::test
