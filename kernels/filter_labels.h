// filter_labels: keeps a point's label only where its slot (group_by_label's slot_of) is a
// mean-shift inlier; -1 elsewhere. PVN3D's centre clustering filter: only the centre inliers'
// keypoint votes are used. Inputs: labels [N] i32, slot_of [N] i32, inliers [1, N] i32.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class FilterLabelsOp : public Op {
 public:
  std::string type() const override { return "filter_labels"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

TensorId add_filter_labels(Graph& g, const std::string& name, TensorId labels, TensorId slot_of,
                           TensorId inliers);

std::vector<int32_t> filter_labels_reference(std::span<const int32_t> labels,
                                             std::span<const int32_t> slot_of,
                                             std::span<const int32_t> inliers);

}  // namespace pvn3d::kernels
