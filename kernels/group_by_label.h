// group_by_label: a stable counting sort of N points by label. Group g collects the points with
// label g (min_label <= g < groups; other labels are left out) in ascending point order, in
// slots [offsets[g], offsets[g+1]). Outputs:
//   0 order      [N] i32  the point in each slot, -1 past the last group
//   1 offsets    [groups + 1] i32
//   2 slot_of    [N] i32  the slot of each point, -1 if left out
//   3 slot_group [N] i32  the group of each slot, -1 past the last group
// Mean-shift and the other voting ops work on these contiguous groups instead of scanning all
// N points with a mask per class.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class GroupByLabelOp : public Op {
 public:
  GroupByLabelOp(int64_t groups, int32_t min_label);
  std::string type() const override { return "group_by_label"; }
  size_t num_outputs() const override { return 4; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t groups_;
  int32_t min_label_;
};

struct Groups {
  TensorId order, offsets, slot_of, slot_group;
};

Groups add_group_by_label(Graph& g, const std::string& name, TensorId labels, int64_t groups,
                          int32_t min_label);

struct GroupsReference {
  std::vector<int32_t> order, offsets, slot_of, slot_group;
};
GroupsReference group_by_label_reference(std::span<const int32_t> labels, int64_t groups,
                                         int32_t min_label);

}  // namespace pvn3d::kernels
