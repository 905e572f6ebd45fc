#include "host/eval/metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pvn3d {

ModelPoints::ModelPoints(std::vector<Eigen::Vector3d> points) : tree_(std::move(points)) {
  if (tree_.size() == 0) throw std::invalid_argument("ModelPoints: no points");
}

double add_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate) {
  // (R p + t) - (R^ p + t^) = (R - R^) p + (t - t^)
  const Eigen::Matrix3d dR = gt.R - estimate.R;
  const Eigen::Vector3d dt = gt.t - estimate.t;
  double sum = 0;
  for (const auto& p : model.points())
    sum += (dR * p + dt).norm();
  return sum / static_cast<double>(model.points().size());
}

double adds_distance(const ModelPoints& model, const Pose& gt, const Pose& estimate) {
  // The tree trick needs an orthonormal R^ (distances preserved); anything else, brute force.
  const double skew = (estimate.R.transpose() * estimate.R - Eigen::Matrix3d::Identity()).norm();
  if (!(skew < 1e-6)) return adds_distance_brute_force(model.points(), gt, estimate);
  // Query point in the estimate's object frame: R^T (R p + t - t^).
  const Eigen::Matrix3d M = estimate.R.transpose() * gt.R;
  const Eigen::Vector3d c = estimate.R.transpose() * (gt.t - estimate.t);
  double sum = 0;
  for (const auto& p : model.points())
    sum += std::sqrt(model.tree().nearest_squared(M * p + c));
  return sum / static_cast<double>(model.points().size());
}

double adds_distance_brute_force(const std::vector<Eigen::Vector3d>& points, const Pose& gt,
                                 const Pose& estimate) {
  if (points.empty()) throw std::invalid_argument("adds_distance_brute_force: no points");
  std::vector<Eigen::Vector3d> est(points.size());
  for (size_t j = 0; j < points.size(); ++j)
    est[j] = estimate.R * points[j] + estimate.t;
  double sum = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d g = gt.R * p + gt.t;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& e : est)
      best = std::min(best, (g - e).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(points.size());
}

}  // namespace pvn3d
