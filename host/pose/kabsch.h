// Least-squares rigid fit (Kabsch), as PVN3D's best_fit_transform computes it: centre both point
// sets, H = A^T B, H = U S V^T, R = V U^T with the last column of V negated when det(R) < 0 (the
// reflection fix), t = b_mean - R a_mean. A are object-frame points, B their camera-frame
// counterparts: the result maps object to camera.
#pragma once

#include <Eigen/Core>
#include <span>

namespace pvn3d::pose {

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
};

// The sums a point-to-point fit needs, so that the device can accumulate them (ICP): count,
// sum of a, sum of b, sum of a b^T.
struct CorrespondenceSums {
  double count = 0;
  Eigen::Vector3d sum_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_b = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_ab = Eigen::Matrix3d::Zero();

  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
};

// Throws std::invalid_argument when the sets differ in size or have fewer than 3 points.
RigidTransform fit_rigid(std::span<const Eigen::Vector3d> a, std::span<const Eigen::Vector3d> b);
// Throws std::invalid_argument when count < 3.
RigidTransform fit_rigid(const CorrespondenceSums& sums);

// Rotation angle of R_a^T R_b in degrees (the geodesic distance between two rotations).
double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace pvn3d::pose
