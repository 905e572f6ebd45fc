#include "host/pose/kabsch.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pvn3d::pose {

void CorrespondenceSums::add(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  count += 1;
  sum_a += a;
  sum_b += b;
  sum_ab += a * b.transpose();
}

RigidTransform fit_rigid(const CorrespondenceSums& s) {
  if (!(s.count >= 3))
    throw std::invalid_argument("a rigid fit needs at least 3 correspondences, got " +
                                std::to_string(s.count));
  const Eigen::Vector3d a_mean = s.sum_a / s.count;
  const Eigen::Vector3d b_mean = s.sum_b / s.count;
  // sum (a - a_mean)(b - b_mean)^T = sum a b^T - n a_mean b_mean^T
  const Eigen::Matrix3d h = s.sum_ab - s.count * a_mean * b_mean.transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d v = svd.matrixV();
  RigidTransform r;
  r.rotation = v * svd.matrixU().transpose();
  if (r.rotation.determinant() < 0) {
    v.col(2) *= -1;
    r.rotation = v * svd.matrixU().transpose();
  }
  r.translation = b_mean - r.rotation * a_mean;
  return r;
}

RigidTransform fit_rigid(std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b) {
  if (a.size() != b.size())
    throw std::invalid_argument("a rigid fit needs matching point sets, got " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()));
  // Centre first, then accumulate: the same numbers as the sums, without the cancellation of
  // sum a b^T - n a_mean b_mean^T for points far from the origin.
  CorrespondenceSums centred;
  Eigen::Vector3d a_mean = Eigen::Vector3d::Zero(), b_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) {
    a_mean += a[i];
    b_mean += b[i];
  }
  if (a.size() < 3) return fit_rigid(CorrespondenceSums{static_cast<double>(a.size())});
  a_mean /= static_cast<double>(a.size());
  b_mean /= static_cast<double>(b.size());
  for (size_t i = 0; i < a.size(); ++i)
    centred.add(a[i] - a_mean, b[i] - b_mean);
  RigidTransform r = fit_rigid(centred);
  r.translation = b_mean - r.rotation * a_mean;
  return r;
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // atan2(sin, cos) of the relative rotation: acos of the trace alone loses half the digits
  // near 0, where the tests look.
  const Eigen::Matrix3d r = a.transpose() * b;
  const double c = (r.trace() - 1.0) / 2.0;
  const double s =
      0.5 * Eigen::Vector3d(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1)).norm();
  return std::atan2(s, c) * 180.0 / M_PI;
}

}  // namespace pvn3d::pose
