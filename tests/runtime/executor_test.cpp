// The graph executor on the device: determinism over replays, memory reuse, barriers, views,
// descriptor paths, profiling and the errors users see.
#include <gtest/gtest.h>

#include <cstring>

#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct Layer {
  int64_t m, k;
  std::vector<float> w, b;
};

// Twenty nodes: five blocks of gemm -> relu -> (mul by a per-channel scale) -> residual add, on
// an odd point count. Built twice from the same numbers: once as a graph, once on the CPU.
struct TwentyNodeNet {
  static constexpr int64_t kC = 24, kN = 999;
  std::vector<Layer> layers;
  std::vector<std::vector<float>> scales;
  std::vector<float> x;

  TwentyNodeNet() {
    x = random_uniform(kC * kN, "net.x");
    for (int i = 0; i < 5; ++i) {
      const std::string t = "net" + std::to_string(i);
      layers.push_back({kC, kC, random_uniform(kC * kC, t + "w", -0.3f, 0.3f),
                        random_uniform(kC, t + "b", -0.1f, 0.1f)});
      scales.push_back(random_uniform(kC, t + "s", 0.5f, 1.0f));
    }
  }

  Graph graph() const {
    Graph g;
    TensorId h = g.input("x", f32({kC, kN}));
    for (int i = 0; i < 5; ++i) {
      const std::string p = "block" + std::to_string(i);
      TensorId y = add_gemm(g, p + ".gemm", h, layers[i].w, layers[i].b, kC, kC);
      TensorId r = add_relu(g, p + ".relu", y);
      TensorId s = g.constant(p + ".scale", Shape{kC, 1}, scales[i]);
      TensorId m = add_mul(g, p + ".mul", r, s);
      h = add_add(g, p + ".add", m, h);
    }
    g.output("y", h);
    return g;
  }

  std::vector<float> reference() const {
    std::vector<float> h = x;
    for (int i = 0; i < 5; ++i) {
      auto y = gemm_reference(h, kC, kN, layers[i].w, layers[i].b, kC, false);
      auto r = relu_reference(y);
      auto m = binary_reference(BinaryKind::kMul, false, Shape{kC, kN}, r, Shape{kC, 1}, scales[i]);
      h = binary_reference(BinaryKind::kAdd, false, Shape{kC, kN}, m, Shape{kC, kN}, h);
    }
    return h;
  }
};

TEST_F(DeviceTest, TwentyNodeGraphGivesTheSameResultOnEveryRun) {
  TwentyNodeNet net;
  Graph g = net.graph();
  ASSERT_EQ(g.num_nodes(), 20u);
  Plan plan(ctx(), g);
  plan.set_input("x", net.x);
  plan.run();
  const std::vector<float> first = plan.output("y");
  PVN3D_EXPECT_CONFORMS("twenty_node_graph", first, net.reference());
  for (int run = 1; run < 100; ++run) {
    plan.run();
    const std::vector<float> again = plan.output("y");
    ASSERT_EQ(0, std::memcmp(first.data(), again.data(), first.size() * 4)) << "run " << run;
  }
}

TEST_F(DeviceTest, DescriptorPoolPathMatchesPushDescriptors) {
  TwentyNodeNet net;
  const auto with_push = run_graph(ctx(), net.graph(), {{"x", net.x}}, "y");
  const auto with_pool = run_graph(pool_context(), net.graph(), {{"x", net.x}}, "y");
  ASSERT_EQ(with_push.size(), with_pool.size());
  EXPECT_EQ(0, std::memcmp(with_push.data(), with_pool.data(), with_push.size() * 4));
}

TEST_F(DeviceTest, ChainGraphPlansFarLessThanTheNaiveSum) {
  // 16 ReLUs in a chain: every intermediate dies right after its consumer runs.
  Graph g;
  TensorId h = g.input("x", f32({64, 1000}));
  for (int i = 0; i < 16; ++i)
    h = add_relu(g, "relu" + std::to_string(i), h);
  g.output("y", h);
  Plan plan(ctx(), g);
  const MemoryReport& m = plan.memory();
  EXPECT_EQ(m.naive_bytes, 17u * 64 * 1000 * 4);
  EXPECT_LE(m.planned_bytes, 3u * 64 * 1000 * 4) << "planned " << m.planned_bytes;
  const auto x = random_uniform(64 * 1000, "chain");
  plan.set_input("x", x);
  plan.run();
  PVN3D_EXPECT_CONFORMS("relu_chain", plan.output("y"), relu_reference(x));
  // Each relu reads what the previous one wrote: one barrier between each pair.
  EXPECT_EQ(plan.barrier_count(), 15u);
}

TEST_F(DeviceTest, IndependentNodesShareNoBarrier) {
  Graph g;
  TensorId x = g.input("x", f32({8, 300}));
  for (int i = 0; i < 4; ++i)
    g.output("y" + std::to_string(i), add_relu(g, "r" + std::to_string(i), x));
  Plan plan(ctx(), g);
  EXPECT_EQ(plan.dispatch_count(), 4u);
  EXPECT_EQ(plan.barrier_count(), 0u);
  const auto x_values = random_uniform(8 * 300, "indep");
  plan.set_input("x", x_values);
  plan.run();
  for (int i = 0; i < 4; ++i)
    PVN3D_EXPECT_CONFORMS("independent_relu_" + std::to_string(i),
                          plan.output("y" + std::to_string(i)), relu_reference(x_values));
}

TEST_F(DeviceTest, ShapesThatDoNotFitAreRefusedAtCompileNamingTheNode) {
  Graph g;
  TensorId x = g.input("x", f32({32, 100}));
  std::vector<float> w1(64 * 32), w2(16 * 48);
  TensorId h = add_gemm(g, "fc1", x, w1, {}, 64, 32);
  TensorId y = add_gemm(g, "fc2", h, w2, {}, 16, 48);  // expects 48 channels, gets 64
  g.output("y", y);
  try {
    Plan plan(ctx(), g);
    FAIL() << "compile accepted a graph whose shapes do not fit";
  } catch (const GraphError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("node 'fc2' (gemm)"), std::string::npos) << m;
    EXPECT_NE(m.find("64 channels"), std::string::npos) << m;
  }
}

// A gemm without bias that writes into `into` (a view) instead of a new tensor.
void add_gemm_into(Graph& g, const std::string& name, TensorId x, const std::vector<float>& w,
                   int64_t m, int64_t k, TensorId into, GemmVariant variant = GemmVariant::kAuto) {
  const int64_t mpad = gemm_padded_rows(m);
  g.add(name, std::make_shared<GemmOp>(m, k, GemmOptions{.variant = variant}),
        {x, g.constant(name + ".weight", Shape{k, mpad}, pack_gemm_weights(w, m, k)),
         g.constant(name + ".bias", Shape{mpad}, std::vector<float>(mpad, 0.0f))},
        {into});
}

TEST_F(DeviceTest, ProducersWriteStraightIntoTheirSliceOfAConcatenation) {
  // cat = [gemm_a(x); gemm_b(x)] without a copy, then relu over the whole. 104 points keep the
  // second slice's offset (5 x 104 floats) aligned.
  const int64_t k = 6, n = 104, ma = 5, mb = 3;
  const auto x = random_uniform(k * n, "cat.x");
  const auto wa = random_uniform(ma * k, "cat.wa"), wb = random_uniform(mb * k, "cat.wb");
  Graph g;
  TensorId xt = g.input("x", f32({k, n}));
  TensorId cat = g.tensor("cat", f32({ma + mb, n}));
  add_gemm_into(g, "gemm_a", xt, wa, ma, k, g.view("cat.a", cat, 0, f32({ma, n})));
  add_gemm_into(g, "gemm_b", xt, wb, mb, k, g.view("cat.b", cat, ma * n, f32({mb, n})));
  g.output("y", add_relu(g, "relu", cat));
  Plan plan(ctx(), g);
  plan.set_input("x", x);
  plan.run();
  auto want = gemm_reference(x, k, n, wa, {}, ma, true);
  auto want_b = gemm_reference(x, k, n, wb, {}, mb, true);
  want.insert(want.end(), want_b.begin(), want_b.end());
  PVN3D_EXPECT_CONFORMS("concat_by_views", plan.output("y"), want);
  // The two producers write disjoint slices: no barrier between them, one before the relu.
  EXPECT_EQ(plan.barrier_count(), 1u);
}

TEST_F(DeviceTest, AMisalignedViewIsRefusedNamingIt) {
  // With 101 points the second slice starts at byte 5 x 101 x 4 = 2020, which no device aligns.
  const int64_t k = 6, n = 101, ma = 5, mb = 3;
  const std::vector<float> wa(ma * k, 0.5f), wb(mb * k, 0.5f);
  Graph g;
  TensorId xt = g.input("x", f32({k, n}));
  TensorId cat = g.tensor("cat", f32({ma + mb, n}));
  add_gemm_into(g, "gemm_a", xt, wa, ma, k, g.view("cat.a", cat, 0, f32({ma, n})));
  add_gemm_into(g, "gemm_b", xt, wb, mb, k, g.view("cat.b", cat, ma * n, f32({mb, n})),
                GemmVariant::kTiled);
  g.output("y", cat);
  try {
    Plan bad(ctx(), g);
    FAIL() << "a misaligned view was bound";
  } catch (const GraphError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("node 'gemm_b'"), std::string::npos) << m;
    EXPECT_NE(m.find("'cat.b'"), std::string::npos) << m;
    EXPECT_NE(m.find("alignment"), std::string::npos) << m;
  }
}

TEST_F(DeviceTest, ReadingATensorNothingWroteIsRefused) {
  Graph g;
  TensorId t = g.tensor("scratch", f32({10}));
  g.output("y", add_relu(g, "relu", t));
  try {
    Plan plan(ctx(), g);
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("node 'relu' (relu) reads 'scratch'"), std::string::npos)
        << e.what();
  }
}

TEST_F(DeviceTest, InputAndOutputMisuseGivesClearErrors) {
  Graph g;
  TensorId x = g.input("points", f32({3, 50}));
  g.output("y", add_relu(g, "relu", x));
  Plan plan(ctx(), g);
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::vector<float> right(150), wrong(149);
  std::vector<int32_t> ints(150);
  EXPECT_NE(message([&] { plan.run(); }).find("input 'points' was never set"), std::string::npos);
  EXPECT_NE(message([&] { plan.output("y"); }).find("before the first run"), std::string::npos);
  EXPECT_NE(
      message([&] { plan.set_input("pts", right); }).find("no input 'pts' (its inputs: points)"),
      std::string::npos);
  EXPECT_NE(message([&] { plan.set_input("points", wrong); }).find("given 149"), std::string::npos);
  EXPECT_NE(message([&] { plan.set_input("points", ints); }).find("given i32"), std::string::npos);
  plan.set_input("points", right);
  plan.run();
  std::vector<float> small(10);
  EXPECT_NE(message([&] { plan.read_output("y", small); }).find("150 values"), std::string::npos);
  EXPECT_NE(message([&] { plan.output("z"); }).find("no output 'z'"), std::string::npos);
}

TEST_F(DeviceTest, ProfileTimesEveryNode) {
  TwentyNodeNet net;
  Plan plan(ctx(), net.graph(), {.profile = true});
  plan.set_input("x", net.x);
  plan.run();
  const auto prof = plan.profile();
  ASSERT_EQ(prof.size(), 20u);
  EXPECT_EQ(prof[0].name, "block0.gemm");
  EXPECT_EQ(prof[0].type, "gemm");
  EXPECT_DOUBLE_EQ(prof[0].flops, 2.0 * 24 * 24 * 999);
  for (const auto& p : prof)
    EXPECT_GE(p.ms, 0.0) << p.name;
}

TEST_F(DeviceTest, IdenticalNodesShareOnePipeline) {
  // A fresh context, so earlier tests' pipelines do not count.
  ContextOptions options = ContextOptions::from_environment();
  options.validation = true;
  Context fresh(options);
  TwentyNodeNet net;
  Plan first(fresh, net.graph());
  // gemm, relu, mul (broadcast), add (same shape): four distinct pipelines for twenty nodes.
  EXPECT_EQ(fresh.pipelines().size(), 4u);
  Plan second(fresh, net.graph());
  EXPECT_EQ(fresh.pipelines().size(), 4u);
  for (const std::string& m : fresh.validation_messages())
    ADD_FAILURE() << m;
}

}  // namespace
}  // namespace pvn3d::test
