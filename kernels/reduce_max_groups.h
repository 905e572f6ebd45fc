// Max over nsample (PointNet++ SA, `F.max_pool2d(..., kernel_size=[1, nsample])`):
// [C, npoint, nsample] -> [C, npoint].
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class ReduceMaxGroupsOp : public Op {
 public:
  std::string type() const override { return "reduce_max_groups"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

// `into` (optional) is a declared [C, npoint] tensor or view to write, e.g. a slice of a
// concatenation.
TensorId add_reduce_max_groups(Graph& g, const std::string& name, TensorId x, TensorId into = {});

std::vector<float> reduce_max_groups_reference(std::span<const float> x, int64_t groups,
                                               int64_t nsample);

}  // namespace pvn3d::kernels
