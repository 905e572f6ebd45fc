// Graph construction and shape inference, no device needed.
#include "runtime/graph.h"

#include <gtest/gtest.h>

#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "runtime/error.h"

namespace pvn3d {
namespace {

std::string graph_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const GraphError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Graph, InfersShapesThroughNodes) {
  Graph g;
  TensorId x = g.input("x", f32({9, 100, 16}));
  std::vector<float> w(32 * 9), b(32);
  TensorId y = kernels::add_gemm(g, "mlp", x, w, b, 32, 9);
  TensorId z = kernels::add_relu(g, "relu", y);
  EXPECT_EQ(g.desc(z), f32({32, 100, 16}));
  EXPECT_EQ(g.desc(g.find("mlp.weight").value()), f32({9, 32}));
}

TEST(Graph, ShapeErrorNamesTheNodeAndTheInput) {
  Graph g;
  TensorId x = g.input("x", f32({100, 50}));
  std::vector<float> w(16 * 128);
  TensorId y = kernels::add_gemm(g, "head.layer2", x, w, {}, 16, 128);
  const std::string m = graph_error([&] { g.desc(y); });
  EXPECT_NE(m.find("node 'head.layer2' (gemm)"), std::string::npos) << m;
  EXPECT_NE(m.find("100 channels"), std::string::npos) << m;
  EXPECT_NE(m.find("K = 128"), std::string::npos) << m;
}

TEST(Graph, BroadcastErrorNamesBothShapes) {
  Graph g;
  TensorId a = g.input("a", f32({3, 4}));
  TensorId b = g.input("b", f32({5}));
  kernels::add_add(g, "sum", a, b);
  const std::string m = graph_error([&] { g.infer_all(); });
  EXPECT_NE(m.find("node 'sum' (add)"), std::string::npos) << m;
  EXPECT_NE(m.find("[3, 4] and [5]"), std::string::npos) << m;
}

TEST(Graph, NamesMustBeUnique) {
  Graph g;
  TensorId x = g.input("x", f32({4}));
  EXPECT_NE(graph_error([&] { g.input("x", f32({4})); }).find("'x' is used twice"),
            std::string::npos);
  kernels::add_relu(g, "r", x);
  EXPECT_NE(graph_error([&] { kernels::add_relu(g, "r", x); }).find("two nodes are named 'r'"),
            std::string::npos);
  g.output("out", x);
  EXPECT_THROW(g.output("out", x), GraphError);
}

TEST(Graph, RejectsEmptyDimensionsAndBadConstants) {
  Graph g;
  EXPECT_NE(graph_error([&] { g.input("x", f32({3, 0})); }).find("at least 1"), std::string::npos);
  std::vector<float> three(3);
  EXPECT_NE(graph_error([&] { g.constant("c", Shape{4}, three); }).find("given 12 bytes"),
            std::string::npos);
}

TEST(Graph, ViewsStayInsideTheirBase) {
  Graph g;
  TensorId cat = g.tensor("cat", f32({6, 10}));
  TensorId top = g.view("cat.top", cat, 0, f32({2, 10}));
  TensorId bottom = g.view("cat.bottom", cat, 20, f32({4, 10}));
  EXPECT_EQ(g.root(bottom).first, cat);
  EXPECT_EQ(g.root(bottom).second, 80u);
  EXPECT_EQ(g.root(top).second, 0u);
  EXPECT_NE(graph_error([&] {
              g.view("too_far", cat, 50, f32({2, 10}));
            }).find("only 60"),
            std::string::npos);
  EXPECT_NE(graph_error([&] { g.view("ints", cat, 0, i32({2})); }).find("is i32"),
            std::string::npos);
}

TEST(Graph, OnlyDeclaredTensorsCanBeWrittenInto) {
  Graph g;
  TensorId x = g.input("x", f32({4}));
  TensorId in_view = g.view("x.view", x, 0, f32({4}));
  auto relu = std::make_shared<kernels::ReluOp>();
  EXPECT_NE(graph_error([&] { g.add("r1", relu, {x}, {x}); }).find("cannot write into 'x'"),
            std::string::npos);
  EXPECT_NE(graph_error([&] { g.add("r2", relu, {x}, {in_view}); }).find("cannot write into"),
            std::string::npos);
  TensorId wrong = g.tensor("wrong", f32({5}));
  g.add("r3", relu, {x}, {wrong});
  const std::string m = graph_error([&] { g.infer_all(); });
  EXPECT_NE(m.find("node 'r3' (relu): output 0 is [4] f32 but the tensor 'wrong'"),
            std::string::npos)
      << m;
}

}  // namespace
}  // namespace pvn3d
