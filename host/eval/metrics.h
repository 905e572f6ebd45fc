// Pose distances of PVN3D's evaluation (docs/pvn3d-notes.md section 7.1), in the
// units of the model points (metres in the evaluator):
//   ADD   = mean_i |(R p_i + t) - (R^ p_i + t^)|
//   ADD-S = mean_i min_j |(R p_i + t) - (R^ p_j + t^)|   (i over the ground-truth-posed points,
//           j over the estimate-posed ones, as PVN3D's cal_adds_cuda and BOP's adi do)
// ADD(S) is ADD-S for symmetric classes and ADD otherwise.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace pvn3d {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// The model points of one object (metres in the evaluator).
class ModelPoints {
 public:
  explicit ModelPoints(std::vector<Eigen::Vector3d> points);
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  std::vector<Eigen::Vector3d> points_;
};

double add_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate);
// A k-d tree over the estimate-posed points answers each ground-truth point's query exactly
// (BOP's adi does the same). Both point sets are posed by the same arithmetic, so an estimate
// equal to the ground truth gives exactly 0.
double adds_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate);
// The same by brute force over all pairs (N^2), as PVN3D computes it; the tests compare the two.
double adds_distance_brute_force(const std::vector<Eigen::Vector3d>& points, const Pose& gt,
                                 const Pose& estimate);

}  // namespace pvn3d
