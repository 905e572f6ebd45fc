// Checks a detection before the tracker takes it as its seed: every object must be one of the
// tracker's model (class id in range, the same class name), have a finite rigid pose and a class
// with model points, and there must be no more of them than the tracker records slots for.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::tracker {

struct SeedObject {
  int class_id = 0, instance = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Throws std::invalid_argument naming the object (its index and class) and what is wrong.
// `classes`: the model's class names ([0] background); `has_model[c]`: class c has model points.
std::vector<SeedObject> checked_seed(const FrameResult& detection,
                                     const std::vector<std::string>& classes,
                                     const std::vector<bool>& has_model, int max_objects);

}  // namespace pvn3d::tracker
