// Mean over the points of every channel, [C, N] -> [C, 1] (DenseFusion's AvgPool1d(N), the
// global feature). Deterministic: a fixed summation tree, no atomics.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class MeanPointsOp : public Op {
 public:
  std::string type() const override { return "mean_points"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

TensorId add_mean_points(Graph& g, const std::string& name, TensorId x);

// CPU reference (double accumulation): [C].
std::vector<float> mean_points_reference(std::span<const float> x, int64_t channels, int64_t n);

}  // namespace pvn3d::kernels
