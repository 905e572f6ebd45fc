// The gather of per-pixel features at N flat pixel indices (PVN3D's `choose`): x is [C, P] or
// [C, H, W] (P = H * W pixels, flattened row-major as PyTorch's view(B, C, -1)), idx is i32 [N],
// out[c, n] = x[c, idx[n]]. An index outside [0, P) gives zeros instead of reading out of
// bounds (the indices come from the host's preprocessing; a bad one must not crash the device).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class GatherPointsOp : public Op {
 public:
  std::string type() const override { return "gather_points"; }
  // Inputs: x [C, ...] f32, idx [N] i32. Output: [C, N].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

TensorId add_gather_points(Graph& g, const std::string& name, TensorId x, TensorId idx);

// CPU reference: x is [c, p].
std::vector<float> gather_points_reference(std::span<const float> x, int64_t c, int64_t p,
                                           std::span<const int32_t> idx);

}  // namespace pvn3d::kernels
