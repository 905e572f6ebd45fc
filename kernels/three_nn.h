// The three nearest known points of every unknown point and the FP interpolation weights
// (PointNet++ `three_nn` and PointnetFPModule's w_i = (1 / (d_i + 1e-8)) / sum, d the Euclidean
// distance); semantics in shaders/three_nn.comp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class ThreeNnOp : public Op {
 public:
  std::string type() const override { return "three_nn"; }
  size_t num_outputs() const override { return 3; }
  // Inputs: unknown [3, n], known [3, m]. Outputs: idx [n, 3] i32, dist2 [n, 3] (squared
  // distances), weight [n, 3].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

struct ThreeNnResult {
  TensorId idx, dist2, weight;
};

ThreeNnResult add_three_nn(Graph& g, const std::string& name, TensorId unknown, TensorId known);

struct ThreeNnReference {
  std::vector<int32_t> idx;   // n x 3
  std::vector<float> dist2;   // n x 3
  std::vector<float> weight;  // n x 3
};
ThreeNnReference three_nn_reference(std::span<const float> unknown, int64_t n,
                                    std::span<const float> known, int64_t m);

}  // namespace pvn3d::kernels
