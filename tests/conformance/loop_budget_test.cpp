// The loop budget (docs/developing.md, "The loop budget"): lavapipe before Mesa 23 (gallivm's loop
// limiter; the project treats every llvmpipe before 25 as limited) ends a SIMD group's loops,
// silently, once they have run 65535 iterations in all. shaders/loop_budget_probe.comp measures
// it on the device the tests run on, and this test checks two things against the measurement:
//   - DeviceInfo::loop_budget, which the data-dependent ops size their dispatches by, never
//     claims less of a limit than the driver has (the other way round only costs speed);
//   - where the limit exists, the cost model every shader's bound in docs/developing.md is
//     computed with: each run of a loop body costs the SIMD group one iteration, all lanes and
//     all loops sharing the count; a loop that lanes leave at different trip counts costs the
//     group its longest trip (plus the failing test); and a loop in a branch that no lane takes
//     still costs one run (the group executes both arms of a branch, masked). A probe loop of
//     `cost` iterations per outer iteration then completes ceil(65535 / cost) outer iterations.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "kernels/shaders.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

constexpr int kOuter = 100000;
constexpr int kSimdGroup = 8;  // the probe's lane index is its position in 8-wide groups

class LoopBudgetProbeOp : public Op {
 public:
  LoopBudgetProbeOp(int mode, int inner) : mode_(mode), inner_(inner) {}
  std::string type() const override { return "loop_budget_probe"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override {
    return {i32({in[0].shape[0]})};
  }
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override {
    struct Push {
      int32_t outer, inner;
      uint32_t count;
      PVN3D_PUSH_FIELDS(Push, outer, inner, count)
    } push{kOuter, inner_, static_cast<uint32_t>(in[0].desc.shape[0])};
    const Pipeline& pipe = rec.pipeline(shaders::loop_budget_probe,
                                        SpecConstants().set(0, kSimdGroup).set_int(1, mode_));
    const Binding b[] = {Binding::write(out[0]), Binding::read(in[0])};
    rec.dispatch(pipe, b, push, grid_1d(push.count, kSimdGroup, rec.device().limits));
  }

 private:
  int mode_, inner_;
};

// Outer iterations each invocation of one 8-wide group completed.
std::vector<int32_t> probe(Context& ctx, int mode, int inner) {
  Graph g;
  TensorId flags = g.input("flags", i32({kSimdGroup}));
  g.output("done", g.add1("probe", std::make_shared<LoopBudgetProbeOp>(mode, inner), {flags}));
  Plan plan(ctx, g);
  plan.set_input("flags", std::vector<int32_t>(kSimdGroup, 0));
  plan.run();
  return output_i32(plan, "done");
}

TEST_F(DeviceTest, LoopBudgetOfTheDriverAndItsCostModel) {
  const DeviceInfo& d = ctx().info();
  const int32_t plain = probe(ctx(), 0, 1)[0];
  std::printf("[loop_budget] %s (%s): a plain loop ran %d of %d iterations; DeviceInfo says %s\n",
              d.name.c_str(), d.driver_info.c_str(), plain, kOuter,
              d.loop_budget ? std::to_string(d.loop_budget).c_str() : "none");
  if (d.loop_budget == 0) {
    EXPECT_EQ(plain, kOuter) << "the driver ends loops early but DeviceInfo::loop_budget says it "
                                "has no limit: the ops would size their dispatches wrongly";
    return;
  }
  if (plain == kOuter) {
    std::printf("[loop_budget] no limit measured: DeviceInfo's budget only costs speed here\n");
    return;
  }
  ASSERT_EQ(plain, static_cast<int32_t>(d.loop_budget)) << "a limit other than DeviceInfo's";
  const int64_t budget = d.loop_budget;
  auto completed = [&](int64_t cost) { return static_cast<int32_t>((budget + cost - 1) / cost); };
  struct Case {
    const char* what;
    int mode, inner;
    int64_t cost;  // iterations per outer iteration, by the model
  } cases[] = {
      {"an inner loop of 3 in a branch no lane takes", 1, 3, 1 + 1},
      {"an inner loop of lane-index trips (0..7)", 2, 1, 1 + (7 + 1)},
      {"inner loops of 1 in both arms of a branch", 3, 1, 1 + 2 + 2},
      {"inner loops of 3 in both arms of a branch", 3, 3, 1 + 4 + 4},
  };
  for (const Case& c : cases) {
    const auto got = probe(ctx(), c.mode, c.inner);
    std::printf("[loop_budget] %-48s cost %lld: %d outer iterations (model %d)\n", c.what,
                static_cast<long long>(c.cost), got[0], completed(c.cost));
    for (int lane = 0; lane < kSimdGroup; ++lane)
      EXPECT_EQ(got[lane], completed(c.cost)) << c.what << ", lane " << lane;
  }
}

}  // namespace
}  // namespace pvn3d::test
