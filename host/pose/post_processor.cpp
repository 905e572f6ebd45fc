#include "host/pose/post_processor.h"

#include <cmath>
#include <stdexcept>

#include "kernels/argmax.h"
#include "kernels/assign_instances.h"
#include "kernels/cluster_instances.h"
#include "kernels/filter_labels.h"
#include "kernels/gather_votes.h"
#include "kernels/group_by_label.h"
#include "kernels/mean_shift.h"

namespace pvn3d::pose {

PostProcessor::PostProcessor(const Model& model, PostProcessOptions options)
    : PostProcessor(model.config, model.objects, model.voting, options) {}

PostProcessor::PostProcessor(const NetworkConfig& config, std::vector<ObjectInfo> objects,
                             VotingSpec voting, PostProcessOptions options)
    : classes_(config.num_classes),
      keypoints_(config.num_keypoints),
      points_(config.num_points),
      objects_(std::move(objects)),
      voting_(voting),
      options_(options) {
  if (static_cast<int>(objects_.size()) != classes_ - 1)
    throw std::invalid_argument("post-processing needs one object per class but background: " +
                                std::to_string(classes_ - 1) + " expected, " +
                                std::to_string(objects_.size()) + " given");
  for (const ObjectInfo& o : objects_) {
    if (static_cast<int>(o.keypoints.size()) != keypoints_)
      throw std::invalid_argument("object '" + o.name + "' has " +
                                  std::to_string(o.keypoints.size()) + " keypoints, the network " +
                                  std::to_string(keypoints_));
  }
  if (!(voting_.bandwidth > 0)) throw std::invalid_argument("the voting bandwidth must be > 0");
  if (options_.multi_instance) {
    if (options_.max_instances_per_class < 1 || options_.max_instances_per_class > 16)
      throw std::invalid_argument("max_instances_per_class must be in 1..16");
    if (options_.min_votes < 1) throw std::invalid_argument("min_votes must be >= 1");
    per_class_ = options_.max_instances_per_class;
  }
}

void PostProcessor::build(Graph& g, const HeadTensors& h, const std::string& prefix) {
  using namespace kernels;
  prefix_ = prefix;
  const auto name = [&](const std::string& n) { return prefix + "." + n; };
  MeanShiftOptions ms;
  ms.bandwidth = voting_.bandwidth;
  ms.max_iterations = options_.max_iterations;
  ms.max_workgroups = options_.mean_shift_workgroups;
  ms.seeds = options_.mean_shift_seeds;
  MeanShiftOptions class_ms_options = ms;
  if (options_.multi_instance) class_ms_options.seeds = MeanShiftSeeds::kAll;

  const TensorId labels = h.labels ? *h.labels : add_argmax(g, name("labels"), h.seg_logits);
  const Groups by_class = add_group_by_label(g, name("by_class"), labels, classes_, 1);
  const TensorId class_votes =
      add_gather_votes(g, name("class_votes"), h.xyz, h.ctr_offsets, by_class.order);
  const MeanShiftTensors class_ms =
      add_mean_shift(g, name("class_centres"), class_votes, by_class.offsets, by_class.slot_group,
                     class_ms_options);

  // Without refinement and with one instance per class, instances are the classes and their
  // centres the ones just found (LineMOD); otherwise points are (re)assigned and every instance's
  // centre votes shifted again (YCB: cal_frame_poses runs the second mean-shift on the refined
  // mask).
  Groups by_instance = by_class;
  MeanShiftTensors centres = class_ms;
  TensorId instance_labels = labels;
  if (voting_.refine_mask || options_.multi_instance) {
    ClusterInstancesOptions co;
    co.per_class = per_class_;
    co.min_votes = options_.multi_instance ? options_.min_votes : 1;
    co.bandwidth = voting_.bandwidth;
    const TensorId table = add_cluster_instances(g, name("instances"), class_ms.seeds,
                                                 class_ms.density, by_class.offsets, co);
    std::vector<float> radii(classes_, 0.0f);
    for (int c = 1; c < classes_; ++c)
      radii[c] = objects_[c - 1].radius;
    const TensorId radius = g.constant(name("radii"), Shape{classes_}, radii);
    instance_labels = add_assign_instances(g, name("assign"), labels, h.xyz, h.ctr_offsets, table,
                                           radius, per_class_, voting_.refine_mask);
    by_instance =
        add_group_by_label(g, name("by_instance"), instance_labels, classes_ * per_class_, 0);
    const TensorId votes =
        add_gather_votes(g, name("instance_votes"), h.xyz, h.ctr_offsets, by_instance.order);
    centres = add_mean_shift(g, name("instance_centres"), votes, by_instance.offsets,
                             by_instance.slot_group, ms);
  }

  Groups kp_groups = by_instance;
  if (voting_.use_center_filter) {
    const TensorId kept = add_filter_labels(g, name("inlier_labels"), instance_labels,
                                            by_instance.slot_of, centres.inliers);
    kp_groups = add_group_by_label(g, name("by_inlier"), kept, classes_ * per_class_, 0);
  }
  const TensorId kp_votes =
      add_gather_votes(g, name("keypoint_votes"), h.xyz, h.kp_offsets, kp_groups.order);
  const MeanShiftTensors kps =
      add_mean_shift(g, name("keypoints"), kp_votes, kp_groups.offsets, kp_groups.slot_group, ms);

  g.output(name("centres"), centres.modes);
  g.output(name("keypoints"), kps.modes);
  const TensorId points =
      add_gather_votes(g, name("points"), h.xyz, std::nullopt, by_instance.order);
  g.output(name("points"), points);
  g.output(name("point_offsets"), by_instance.offsets);
}

std::vector<InstancePose> PostProcessor::read(const Plan& plan) const {
  const int slots = instance_slots();
  std::vector<float> centres(slots * 4), kps(keypoints_ * slots * 4);
  plan.read_output(prefix_ + ".centres", centres);
  plan.read_output(prefix_ + ".keypoints", kps);
  std::vector<InstancePose> out;
  for (int s = 0; s < slots; ++s) {
    const int cls = s / per_class_;
    if (cls < 1 || centres[s * 4 + 3] <= 0) continue;
    InstancePose ip;
    ip.class_id = cls;
    ip.instance = s % per_class_;
    ip.num_points = static_cast<int>(centres[s * 4 + 3]);
    ip.center = Eigen::Vector3d(centres[s * 4], centres[s * 4 + 1], centres[s * 4 + 2]);
    bool complete = true;
    for (int k = 0; k < keypoints_; ++k) {
      const float* m = &kps[(k * slots + s) * 4];
      complete = complete && m[3] > 0;
      ip.keypoints.emplace_back(m[0], m[1], m[2]);
      ip.num_inliers = static_cast<int>(m[3]);
    }
    if (!complete) continue;
    // 9 correspondences: the K keypoints and the centre (the mean of the corners).
    const ObjectInfo& obj = objects_[cls - 1];
    std::vector<Eigen::Vector3d> model, camera;
    for (int k = 0; k < keypoints_; ++k) {
      model.emplace_back(obj.keypoints[k][0], obj.keypoints[k][1], obj.keypoints[k][2]);
      camera.push_back(ip.keypoints[k]);
    }
    model.emplace_back(obj.center[0], obj.center[1], obj.center[2]);
    camera.push_back(ip.center);
    ip.pose = fit_rigid(model, camera);
    double err2 = 0;
    for (size_t i = 0; i < model.size(); ++i)
      err2 += (ip.pose.apply(model[i]) - camera[i]).squaredNorm();
    ip.fit_rmse = std::sqrt(err2 / static_cast<double>(model.size()));
    out.push_back(std::move(ip));
  }
  return out;
}

InstancePoints PostProcessor::read_points(const Plan& plan) const {
  InstancePoints p;
  p.points.resize(static_cast<size_t>(points_) * 4);
  p.offsets.resize(instance_slots() + 1);
  plan.read_output(prefix_ + ".points", p.points);
  plan.read_output(prefix_ + ".point_offsets", p.offsets);
  p.per_class = per_class_;
  return p;
}

}  // namespace pvn3d::pose
