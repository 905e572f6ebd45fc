// Inverse-distance interpolation from three neighbours (PointNet++ `three_interpolate`):
// features [C, m], idx and weight [n, 3] (three_nn's) -> [C, n].
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class ThreeInterpolateOp : public Op {
 public:
  std::string type() const override { return "three_interpolate"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

// `into` (optional): a declared [C, n] tensor or view to write (FP's concatenation).
TensorId add_three_interpolate(Graph& g, const std::string& name, TensorId features, TensorId idx,
                               TensorId weight, TensorId into = {});

std::vector<float> three_interpolate_reference(std::span<const float> features, int64_t channels,
                                               int64_t m, std::span<const int32_t> idx,
                                               std::span<const float> weight, int64_t n);

}  // namespace pvn3d::kernels
