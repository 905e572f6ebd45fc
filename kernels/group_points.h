// Grouping of one SA scale (PointNet++ QueryAndGroup, use_xyz = true): gathers each centre's
// neighbours (one scale's columns of ball_query's output) into [3 + C, npoint, nsample] =
// [relative xyz (neighbour - centre, not divided by the radius), features], ready for the shared
// MLP (gemm over the flattened npoint x nsample columns).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class GroupPointsOp : public Op {
 public:
  // Reads columns [offset, offset + nsample) of the idx rows.
  GroupPointsOp(int64_t offset, int64_t nsample);
  std::string type() const override { return "group_points"; }
  // Inputs: xyz [3, N], features [C, N], centres [3, npoint], idx [npoint, total] i32.
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t offset_, nsample_;
};

TensorId add_group_points(Graph& g, const std::string& name, TensorId xyz, TensorId features,
                          TensorId centres, TensorId idx, int64_t offset, int64_t nsample);

// CPU reference: [3 + C, npoint, nsample].
std::vector<float> group_points_reference(std::span<const float> xyz,
                                          std::span<const float> features, int64_t channels,
                                          int64_t n, std::span<const float> centres, int64_t npoint,
                                          std::span<const int32_t> idx, int64_t total,
                                          int64_t offset, int64_t nsample);

}  // namespace pvn3d::kernels
