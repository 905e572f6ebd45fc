// binary (add, mul, broadcast, fused relu), relu and prelu against their CPU references.
#include <gtest/gtest.h>

#include "kernels/elementwise.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::BinaryKind;

std::string shape_tag(const Shape& s) {
  std::string t;
  for (size_t i = 0; i < s.rank(); ++i)
    t += (i ? "x" : "") + std::to_string(s[i]);
  return t;
}

struct BinaryCase {
  BinaryKind kind;
  Shape a, b;
  bool relu;
  std::string name() const {
    return std::string("binary_") + (kind == BinaryKind::kAdd ? "add" : "mul") + "_" +
           shape_tag(a) + "_by_" + shape_tag(b) + (relu ? "_relu" : "");
  }
};

void PrintTo(const BinaryCase& c, std::ostream* os) {
  *os << c.name();
}

class BinaryConformance : public DeviceTest, public ::testing::WithParamInterface<BinaryCase> {};

TEST_P(BinaryConformance, MatchesReference) {
  const BinaryCase& c = GetParam();
  const auto a = random_uniform(c.a.numel(), c.name() + "a");
  const auto b = random_uniform(c.b.numel(), c.name() + "b");
  Graph g;
  TensorId at = g.input("a", f32(c.a));
  TensorId bt = g.input("b", f32(c.b));
  TensorId y = c.kind == BinaryKind::kAdd ? kernels::add_add(g, "op", at, bt, c.relu)
                                          : kernels::add_mul(g, "op", at, bt);
  g.output("y", y);
  const auto got = run_graph(ctx(), g, {{"a", a}, {"b", b}}, "y");
  const auto want = kernels::binary_reference(c.kind, c.relu, c.a, a, c.b, b);
  PVN3D_EXPECT_CONFORMS(c.name(), got, want);
}

INSTANTIATE_TEST_SUITE_P(
    table, BinaryConformance,
    ::testing::Values(BinaryCase{BinaryKind::kAdd, {1}, {1}, false},
                      BinaryCase{BinaryKind::kAdd, {1000}, {1000}, false},
                      BinaryCase{BinaryKind::kAdd, {3, 17}, {3, 17}, true},
                      BinaryCase{BinaryKind::kMul, {129, 3}, {129, 3}, false},
                      BinaryCase{BinaryKind::kAdd, {5, 7, 3}, {7, 1}, false},
                      BinaryCase{BinaryKind::kMul, {4, 1, 6}, {1, 5, 1}, false},
                      BinaryCase{BinaryKind::kAdd, {1}, {17, 129}, true},
                      BinaryCase{BinaryKind::kMul, {2, 3, 4, 5}, {3, 1, 5}, false},
                      BinaryCase{BinaryKind::kMul, {64, 1}, {64, 333}, false},
                      BinaryCase{BinaryKind::kAdd, {1024, 1}, {1, 1}, false}),
    [](const auto& info) { return info.param.name(); });

struct UnaryCase {
  bool prelu;
  Shape x;
  int64_t slopes;  // prelu: 1 or x[0]
  std::string name() const {
    return std::string(prelu ? "prelu_" : "relu_") + shape_tag(x) +
           (prelu ? "_slopes" + std::to_string(slopes) : "");
  }
};

void PrintTo(const UnaryCase& c, std::ostream* os) {
  *os << c.name();
}

class UnaryConformance : public DeviceTest, public ::testing::WithParamInterface<UnaryCase> {};

TEST_P(UnaryConformance, MatchesReference) {
  const UnaryCase& c = GetParam();
  const auto x = random_uniform(c.x.numel(), c.name() + "x");
  Graph g;
  TensorId xt = g.input("x", f32(c.x));
  std::vector<float> slopes;
  TensorId y;
  if (c.prelu) {
    slopes = random_uniform(c.slopes, c.name() + "s", 0.0f, 0.5f);
    y = kernels::add_prelu(g, "op", xt, slopes);
  } else {
    y = kernels::add_relu(g, "op", xt);
  }
  g.output("y", y);
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  const auto want = c.prelu ? kernels::prelu_reference(c.x, x, slopes) : kernels::relu_reference(x);
  PVN3D_EXPECT_CONFORMS(c.name(), got, want);
}

INSTANTIATE_TEST_SUITE_P(
    table, UnaryConformance,
    ::testing::Values(UnaryCase{false, {1}, 0}, UnaryCase{false, {17}, 0},
                      UnaryCase{false, {129, 3}, 0}, UnaryCase{false, {1000}, 0},
                      // More than 65535 x 128 elements: the dispatch spills into a 2-D grid.
                      UnaryCase{false, {3, 2900, 1000}, 0}, UnaryCase{true, {1}, 1},
                      UnaryCase{true, {3, 5, 7}, 1}, UnaryCase{true, {17, 129}, 17},
                      UnaryCase{true, {1, 1000}, 1}, UnaryCase{true, {64, 33, 3}, 64}),
    [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace pvn3d::test
