// icp_correspond: one point-to-point ICP step's device part. Every observed point of an instance
// (slot order, as PostProcessor's instance points) is taken into the object frame by the
// instance's current pose and matched to its nearest model point (brute force over the class's
// model points; pairs beyond the pose's max distance are dropped); then, per instance, the sums a
// rigid fit needs are reduced. The host solves the 3x3 problem (host/pose/kabsch.h) and sends
// the next pose.
//
// Inputs: points [N, 4] f32 (xyz, w unused), offsets [S + 1] i32 (instance s owns slots
//         [offsets[s], offsets[s+1])), poses [S, 16] f32 (R row-major, t, max distance, active
//         flag, 2 unused), model [classes, M, 4] f32, counts [classes] i32 (model points per
//         class); instance s is of class s / per_class.
// Outputs: 0 sums [S, 16] f32: count, sum a (3), sum b (3), sum a b^T (9, row-major), with
//            a = model point and b = observed point - t
//          1 match [N] i32: the model point of each slot, -1 for none
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

constexpr int kIcpPoseWords = 16;
constexpr int kIcpSumWords = 16;

class IcpCorrespondOp : public Op {
 public:
  explicit IcpCorrespondOp(int per_class);
  std::string type() const override { return "icp_correspond"; }
  size_t num_outputs() const override { return 2; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int per_class_;
};

struct IcpTensors {
  TensorId sums, match;
};

IcpTensors add_icp_correspond(Graph& g, const std::string& name, TensorId points, TensorId offsets,
                              TensorId poses, TensorId model, TensorId counts, int per_class);

struct IcpReference {
  std::vector<float> sums;
  std::vector<int32_t> match;
};
IcpReference icp_correspond_reference(std::span<const float> points,
                                      std::span<const int32_t> offsets,
                                      std::span<const float> poses, std::span<const float> model,
                                      std::span<const int32_t> counts, int per_class);

}  // namespace pvn3d::kernels
