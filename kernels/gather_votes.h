// gather_votes: the votes of grouped points, in slot order, as xyzw (w = 1; zeros for empty
// slots). Inputs: xyz [3, N], offsets [3B, N] (channel b*3 + c: PVN3D's keypoint head layout;
// [3, N] for the centre head) or none, order [N] i32 (group_by_label). Output [B, N, 4]:
// vote = point - offset (PVN3D's offsets point from the target to the point), or the point
// itself without offsets.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class GatherVotesOp : public Op {
 public:
  explicit GatherVotesOp(bool has_offsets) : has_offsets_(has_offsets) {}
  std::string type() const override { return "gather_votes"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  bool has_offsets_;
};

TensorId add_gather_votes(Graph& g, const std::string& name, TensorId xyz,
                          std::optional<TensorId> offsets, TensorId order);

// `offsets` empty: no offsets. Returns [B, N, 4].
std::vector<float> gather_votes_reference(std::span<const float> xyz,
                                          std::span<const float> offsets,
                                          std::span<const int32_t> order, int64_t batches);

}  // namespace pvn3d::kernels
