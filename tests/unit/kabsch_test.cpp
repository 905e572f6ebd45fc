// The host-side rigid fit: exact recovery, the reflection fix, the sums form ICP uses, and bad
// input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>

#include "host/pose/kabsch.h"

namespace pvn3d::pose {
namespace {

std::vector<Eigen::Vector3d> random_points(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i)
    p.emplace_back(u(rng), u(rng), u(rng));
  return p;
}

RigidTransform some_pose() {
  RigidTransform t;
  t.rotation = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()).matrix();
  t.translation = Eigen::Vector3d(0.2, -0.1, 0.9);
  return t;
}

TEST(Kabsch, RecoversAnExactTransform) {
  const auto a = random_points(9, 1);
  const RigidTransform truth = some_pose();
  std::vector<Eigen::Vector3d> b;
  for (const auto& p : a)
    b.push_back(truth.apply(p));
  const RigidTransform got = fit_rigid(a, b);
  EXPECT_LT((got.rotation - truth.rotation).norm(), 1e-12);
  EXPECT_LT((got.translation - truth.translation).norm(), 1e-12);
}

TEST(Kabsch, SumsGiveTheSameFit) {
  const auto a = random_points(50, 2);
  const RigidTransform truth = some_pose();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  std::vector<Eigen::Vector3d> b;
  CorrespondenceSums sums;
  for (const auto& p : a) {
    b.push_back(truth.apply(p) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    sums.add(p, b.back());
  }
  const RigidTransform direct = fit_rigid(a, b), from_sums = fit_rigid(sums);
  EXPECT_LT((direct.rotation - from_sums.rotation).norm(), 1e-9);
  EXPECT_LT((direct.translation - from_sums.translation).norm(), 1e-9);
  EXPECT_LT(rotation_error_deg(direct.rotation, truth.rotation), 1.0);
}

// A mirrored target: the unconstrained optimum is a reflection (det -1); the fix must return a
// proper rotation, the best one (PVN3D negates the last row of V^T).
TEST(Kabsch, NeverReturnsAReflection) {
  const auto a = random_points(9, 4);
  std::vector<Eigen::Vector3d> b;
  for (const auto& p : a)
    b.emplace_back(-p.x(), p.y(), p.z());
  const RigidTransform got = fit_rigid(a, b);
  EXPECT_NEAR(got.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((got.rotation.transpose() * got.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // Any other rotation fits no better: compare with a few perturbations.
  auto cost = [&](const RigidTransform& t) {
    double c = 0;
    for (size_t i = 0; i < a.size(); ++i)
      c += (t.apply(a[i]) - b[i]).squaredNorm();
    return c;
  };
  for (int k = 0; k < 3; ++k) {
    RigidTransform other = got;
    other.rotation = got.rotation * Eigen::AngleAxisd(0.05, Eigen::Vector3d::Unit(k)).matrix();
    EXPECT_LE(cost(got), cost(other));
  }
}

TEST(Kabsch, RejectsBadInput) {
  const auto a = random_points(9, 5);
  const auto b = random_points(8, 6);
  EXPECT_THROW(fit_rigid(a, b), std::invalid_argument);
  const std::vector<Eigen::Vector3d> two(a.begin(), a.begin() + 2);
  EXPECT_THROW(fit_rigid(two, two), std::invalid_argument);
  EXPECT_THROW(fit_rigid(CorrespondenceSums{}), std::invalid_argument);
}

TEST(Kabsch, RotationErrorIsTheGeodesicAngle) {
  const Eigen::Matrix3d r = some_pose().rotation;
  const Eigen::Matrix3d d = Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_NEAR(rotation_error_deg(r, r * d), 0.3, 1e-9);
  EXPECT_NEAR(rotation_error_deg(r, r), 0.0, 1e-6);
}

}  // namespace
}  // namespace pvn3d::pose
