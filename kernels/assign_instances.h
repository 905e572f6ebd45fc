// assign_instances: the instance of every foreground point, from its centre vote (point - centre
// offset). With `refine` (YCB mask refinement, docs/pvn3d-notes.md 6.2) the nearest instance of
// any class takes the point when the vote lies within 0.8 x that class's radius, which may change
// its class; otherwise the point goes to the nearest instance of its own argmax class.
//
// Inputs: labels [N] i32, xyz [3, N], centre offsets [3, N], instance table [classes * per_class,
// 8] (cluster_instances), radii [classes] f32 (index 0, the background, unused).
// Output: [N] i32 instance row, -1 for the background and classes without instances.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class AssignInstancesOp : public Op {
 public:
  AssignInstancesOp(int per_class, bool refine) : per_class_(per_class), refine_(refine) {}
  std::string type() const override { return "assign_instances"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int per_class_;
  bool refine_;
};

TensorId add_assign_instances(Graph& g, const std::string& name, TensorId labels, TensorId xyz,
                              TensorId ctr_offsets, TensorId table, TensorId radii, int per_class,
                              bool refine);

std::vector<int32_t> assign_instances_reference(
    std::span<const int32_t> labels, std::span<const float> xyz, std::span<const float> ctr_offsets,
    std::span<const float> table, std::span<const float> radii, int per_class, bool refine);

}  // namespace pvn3d::kernels
