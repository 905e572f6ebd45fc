// Elementwise ops: add and mul with NumPy broadcasting (optionally fused with ReLU), relu, prelu.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

enum class BinaryKind { kAdd, kMul };

class BinaryOp : public Op {
 public:
  BinaryOp(BinaryKind kind, bool relu) : kind_(kind), relu_(relu) {}
  std::string type() const override;
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  BinaryKind kind_;
  bool relu_;
};

class ReluOp : public Op {
 public:
  std::string type() const override { return "relu"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

// Inputs: x [C, ...] and the slopes [1] (one shared, nn.PReLU's default) or [C].
class PReluOp : public Op {
 public:
  std::string type() const override { return "prelu"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

TensorId add_add(Graph& g, const std::string& name, TensorId a, TensorId b, bool relu = false);
TensorId add_mul(Graph& g, const std::string& name, TensorId a, TensorId b);
TensorId add_relu(Graph& g, const std::string& name, TensorId x);
// Adds the slopes as a constant named "<name>.weight".
TensorId add_prelu(Graph& g, const std::string& name, TensorId x, std::span<const float> slopes);

// NumPy broadcast of two shapes (right-aligned; each pair equal or one of them 1).
// Throws std::invalid_argument naming both shapes when they do not broadcast.
Shape broadcast_shapes(const Shape& a, const Shape& b);

// CPU references.
std::vector<float> binary_reference(BinaryKind kind, bool relu, const Shape& a_shape,
                                    std::span<const float> a, const Shape& b_shape,
                                    std::span<const float> b);
std::vector<float> relu_reference(std::span<const float> x);
std::vector<float> prelu_reference(const Shape& x_shape, std::span<const float> x,
                                   std::span<const float> slopes);

}  // namespace pvn3d::kernels
