// three_interpolate against three_interpolate_reference, on three_nn-like inputs and odd sizes,
// alone and writing its slice of FP's [interpolated, skip] concatenation.
#include <gtest/gtest.h>

#include <random>

#include "kernels/three_interpolate.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

struct InterpCase {
  int64_t channels, m, n;
  std::string name() const {
    return "three_interpolate_C" + std::to_string(channels) + "_m" + std::to_string(m) + "_n" +
           std::to_string(n);
  }
};

void PrintTo(const InterpCase& c, std::ostream* os) {
  *os << c.name();
}

struct Inputs {
  std::vector<float> features, weight;
  std::vector<int32_t> idx;
};

Inputs make_inputs(const InterpCase& c) {
  Inputs in;
  in.features = random_uniform(static_cast<size_t>(c.channels * c.m), c.name() + "f", -50, 200);
  in.weight = random_uniform(static_cast<size_t>(3 * c.n), c.name() + "w", 0.0f, 1.0f);
  std::mt19937 rng(static_cast<uint32_t>(c.m * 7 + c.n));
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(c.m - 1));
  in.idx.resize(static_cast<size_t>(3 * c.n));
  for (int32_t& v : in.idx)
    v = pick(rng);
  return in;
}

// Runs graph g on the case's inputs and checks its output `out` against the CPU reference.
void expect_conforms(Context& ctx, const Graph& g, const InterpCase& c, const Inputs& in,
                     const std::string& name, const std::string& out) {
  Plan plan(ctx, g);
  plan.set_input("features", in.features);
  plan.set_input("idx", in.idx);
  plan.set_input("weight", in.weight);
  plan.run();
  PVN3D_EXPECT_CONFORMS(
      name, plan.output(out),
      kernels::three_interpolate_reference(in.features, c.channels, c.m, in.idx, in.weight, c.n));
}

class ThreeInterpolateConformance : public DeviceTest,
                                    public ::testing::WithParamInterface<InterpCase> {};

TEST_P(ThreeInterpolateConformance, MatchesReference) {
  const InterpCase& c = GetParam();
  const Inputs in = make_inputs(c);
  Graph g;
  TensorId f = g.input("features", f32({c.channels, c.m}));
  TensorId i = g.input("idx", i32({c.n, 3}));
  TensorId w = g.input("weight", f32({c.n, 3}));
  g.output("out", kernels::add_three_interpolate(g, "interp", f, i, w));
  expect_conforms(ctx(), g, c, in, c.name(), "out");
}

INSTANTIATE_TEST_SUITE_P(table, ThreeInterpolateConformance,
                         ::testing::Values(InterpCase{1, 1, 1}, InterpCase{3, 2, 17},
                                           InterpCase{17, 129, 1000}, InterpCase{96, 32, 64},
                                           InterpCase{256, 2048, 1003}),
                         [](const auto& info) { return info.param.name(); });

TEST_F(DeviceTest, ThreeInterpolateWritesTheFirstRowsOfAConcatenation) {
  const InterpCase c{24, 40, 128};
  const Inputs in = make_inputs(c);
  Graph g;
  TensorId cat = g.tensor("cat", f32({c.channels + 8, c.n}));
  TensorId head = g.view("cat.interp", cat, 0, f32({c.channels, c.n}));
  kernels::add_three_interpolate(g, "interp", g.input("features", f32({c.channels, c.m})),
                                 g.input("idx", i32({c.n, 3})), g.input("weight", f32({c.n, 3})),
                                 head);
  g.output("head", head);
  expect_conforms(ctx(), g, c, in, "three_interpolate_into_slice", "head");
}

}  // namespace
}  // namespace pvn3d::test
