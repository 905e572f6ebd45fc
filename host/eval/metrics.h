// Pose distances of PVN3D's evaluation (../shared/reference/pvn3d-spec.md section 5.1), in the
// units of the model points (metres in the evaluator):
//   ADD   = mean_i |(R p_i + t) - (R^ p_i + t^)|
//   ADD-S = mean_i min_j |(R p_i + t) - (R^ p_j + t^)|   (i over the ground-truth-posed points,
//           j over the estimate-posed ones, as PVN3D's cal_adds_cuda and BOP's adi do)
// ADD(S) is ADD-S for symmetric classes and ADD otherwise.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "host/eval/kdtree.h"

namespace pvn3d {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// The model points of one object, indexed once for ADD-S.
class ModelPoints {
 public:
  explicit ModelPoints(std::vector<Eigen::Vector3d> points);
  const std::vector<Eigen::Vector3d>& points() const { return tree_.points(); }
  const KdTree& tree() const { return tree_; }

 private:
  KdTree tree_;
};

double add_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate);
// Uses the k-d tree: the nearest estimate-posed point to g is the nearest model point to
// R^T (g - t^), so the tree is built once per model rather than once per pose.
double adds_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate);
// The same by brute force over all pairs (N^2), as PVN3D computes it; the tests compare the two.
double adds_distance_brute_force(const std::vector<Eigen::Vector3d>& points, const Pose& gt,
                                 const Pose& estimate);

}  // namespace pvn3d
