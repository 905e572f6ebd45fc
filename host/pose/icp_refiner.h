// IcpRefiner: optional point-to-point ICP of each instance's pose against the instance's
// observed points (PVN3D's +ICP, docs/pvn3d-notes.md 6.7). The model side is a point set per class
// in the object frame, supplied by the caller (for example sampled from the object's PLY/BOP
// mesh): the K keypoints are far too few. Per iteration the device matches every observed point
// to its nearest model point under the current pose and reduces the fit's sums
// (kernels/icp.h); the host solves the 3x3 fit (Kabsch) and sends the next pose.
//
// It has its own small plan, built once: per frame, refine() uploads the instance points that
// PostProcessor::read_points() returned, then runs `iterations` times.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "host/pose/post_processor.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d::pose {

struct IcpOptions {
  int iterations = 8;
  // Pairs farther apart than this (metres) are ignored: the outliers and the object's other side.
  float max_distance = 0.02f;
};

class IcpRefiner {
 public:
  // model_points[c]: the points of class c (object frame, metres); [0] (the background) and
  // classes left empty are not refined. num_points = N, per_class as the PostProcessor's.
  IcpRefiner(Context& ctx, const std::vector<std::vector<Eigen::Vector3f>>& model_points,
             int num_points, int per_class, IcpOptions options = {});
  ~IcpRefiner();

  // Refines `poses` in place (instances of classes without model points are left as they are).
  void refine(const InstancePoints& points, std::vector<InstancePose>& poses);
  // One run with no instance active (every slot's points empty, every pose off), so that the
  // correspondence shader is compiled before the first refine() (EstimatorOptions::warm_up).
  // refine() sets every input again: its results do not depend on this.
  void warm_up();

 private:
  IcpOptions options_;
  int classes_, per_class_, points_;
  std::vector<bool> has_model_;
  std::unique_ptr<Plan> plan_;
};

}  // namespace pvn3d::pose
