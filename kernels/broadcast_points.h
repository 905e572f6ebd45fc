// [C, 1] or [C, N] -> [C, N]: repeats a per-channel value over the points (DenseFusion's global
// feature, `.repeat(1, 1, N)`), or copies a [C, N] tensor into a slice of a concatenation when its
// producer cannot write there itself (a graph input, an unaligned slice).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class BroadcastPointsOp : public Op {
 public:
  explicit BroadcastPointsOp(int64_t n);
  std::string type() const override { return "broadcast_points"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t n_;
};

// x is [C, 1] or [C, n]; `into` (optional) a declared [C, n] tensor or view to write.
TensorId add_broadcast_points(Graph& g, const std::string& name, TensorId x, int64_t n,
                              TensorId into = {});

std::vector<float> broadcast_points_reference(std::span<const float> x, int64_t channels,
                                              int64_t x_cols, int64_t n);

}  // namespace pvn3d::kernels
