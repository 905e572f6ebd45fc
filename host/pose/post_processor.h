// PostProcessor: PVN3D's post-processing (docs/pvn3d-notes.md 6) as graph nodes, plus the
// host-side fit. From the heads (segmentation logits [classes, N], keypoint offsets [3K, N] with
// channel k*3 + c, centre offsets [3, N]) and the sampled points xyz [3, N]:
//
//   device: argmax labels (or HeadTensors::labels, given with the frame) -> group the points by
//           class -> mean-shift of each class's centre votes
//           -> instances (PVN3D: the one densest mode per class; multi-instance: every mode with
//           at least min_votes converged seeds) -> [YCB] mask refinement at 0.8 x radius and
//           assignment of points to instances -> mean-shift of each instance's centre votes
//           (centre and inliers) -> [YCB] keep the inliers' keypoint votes -> mean-shift of each
//           keypoint's votes per instance
//   host:   read back K + 1 modes per instance, Kabsch over the K model keypoints + the object
//           centre (the mean of its corners) -> object-to-camera pose
//
// VotingSpec (host/model_file.h) selects YCB (use_center_filter, refine_mask) or LineMOD (all of a
// class's keypoint votes, no refinement). Everything is recorded once in the plan; a class that is
// absent costs nothing but a few state checks per dispatch.
//
// Use (an estimator builds preprocessing + network + this onto one graph at creation):
//   PostProcessor post(model, options);
//   post.build(graph, {seg, kp, ctr, xyz});     // adds nodes and the outputs it reads back
//   Plan plan(ctx, graph);
//   ... per frame: set inputs, plan.run(), then
//   std::vector<InstancePose> poses = post.read(plan);
//   (optional) IcpRefiner (host/pose/icp_refiner.h) with post.read_points(plan).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "host/model_file.h"
#include "host/pose/kabsch.h"
#include "kernels/mean_shift.h"
#include "runtime/graph.h"
#include "runtime/plan.h"

namespace pvn3d::pose {

struct PostProcessOptions {
  // Beyond the official code (one instance per class, github.com/ethnhe/PVN3D/issues/104): every
  // centre cluster with at least min_votes converged seeds becomes an instance, up to
  // max_instances_per_class.
  bool multi_instance = false;
  int max_instances_per_class = 4;
  int min_votes = 30;
  int max_iterations = 300;  // per mean-shift
  // kAll: PVN3D's mean-shift (every seed moves until the largest shift is below 8e-5 m). kDensest:
  // only the seed that becomes the mode moves (kernels/mean_shift.h): modes within micrometres
  // of kAll's, far cheaper on CPU devices (bench/RESULTS.md). The class stage of the
  // multi-instance mode always uses kAll: it clusters all converged seeds.
  kernels::MeanShiftSeeds mean_shift_seeds = kernels::MeanShiftSeeds::kAll;
  // 0: the device default (see kernels/mean_shift.h).
  uint32_t mean_shift_workgroups = 0;
};

struct HeadTensors {
  TensorId seg_logits;   // [classes, N]
  TensorId kp_offsets;   // [3K, N], channel k*3 + c; voted keypoint = point - offset
  TensorId ctr_offsets;  // [3, N]
  TensorId xyz;          // [3, N], the points the offsets refer to
  // [N] i32 class per point to vote with instead of the argmax of seg_logits (labels given with
  // the frame: ground-truth masks); the logits are then not read.
  std::optional<TensorId> labels = std::nullopt;
};

struct InstancePose {
  int class_id = 0;
  int instance = 0;     // 0.. within its class (always 0 in single-instance mode)
  RigidTransform pose;  // object -> camera
  int num_points = 0;   // points assigned to the instance
  int num_inliers = 0;  // of those, the keypoint votes used (the centre inliers with the filter)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // voted centre, camera frame
  std::vector<Eigen::Vector3d> keypoints;            // voted keypoints, camera frame
  double fit_rmse = 0;  // RMS distance of the 9 fitted correspondences (metres)
};

// The points of each instance, in slot order (for ICP): points [N, 4] xyzw, instance s owns slots
// [offsets[s], offsets[s+1]); the class of instance s is s / per_class.
struct InstancePoints {
  std::vector<float> points;
  std::vector<int32_t> offsets;
  int per_class = 1;
};

class PostProcessor {
 public:
  // Throws std::invalid_argument when the model's objects and the options do not fit.
  PostProcessor(const Model& model, PostProcessOptions options = {});
  PostProcessor(const NetworkConfig& config, std::vector<ObjectInfo> objects, VotingSpec voting,
                PostProcessOptions options = {});

  // Adds the nodes and the outputs "<prefix>.*" that read() needs. Call once per graph.
  void build(Graph& g, const HeadTensors& heads, const std::string& prefix = "pose");

  // The poses of the last run, ordered by class, then instance.
  std::vector<InstancePose> read(const Plan& plan) const;
  InstancePoints read_points(const Plan& plan) const;

  int instance_slots() const { return classes_ * per_class_; }
  int per_class() const { return per_class_; }

 private:
  int classes_, keypoints_, points_;
  std::vector<ObjectInfo> objects_;
  VotingSpec voting_;
  PostProcessOptions options_;
  int per_class_ = 1;
  std::string prefix_;
};

}  // namespace pvn3d::pose
