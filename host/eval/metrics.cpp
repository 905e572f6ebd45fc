#include "host/eval/metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "host/eval/kdtree.h"

namespace pvn3d {

ModelPoints::ModelPoints(std::vector<Eigen::Vector3d> points) : points_(std::move(points)) {
  if (points_.empty()) throw std::invalid_argument("ModelPoints: no points");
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
  std::vector<Eigen::Vector3d> est(model.points().size());
  for (size_t j = 0; j < est.size(); ++j)
    est[j] = estimate.R * model.points()[j] + estimate.t;
  const KdTree tree(std::move(est));
  double sum = 0;
  for (const auto& p : model.points())
    sum += std::sqrt(tree.nearest_squared(gt.R * p + gt.t));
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
