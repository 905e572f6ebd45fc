// ADD and ADD-S on cases computed by hand, and the k-d tree against brute force.
#include "host/eval/metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "host/eval/kdtree.h"

namespace pvn3d {
namespace {

Pose translated(double x, double y, double z) {
  Pose p;
  p.t = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(Metrics, AddOfATranslationIsItsLength) {
  ModelPoints m({{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {3, 4, 5}});
  EXPECT_NEAR(add_distance(m, Pose{}, translated(0.03, 0.04, 0)), 0.05, 1e-15);
  EXPECT_EQ(add_distance(m, Pose{}, Pose{}), 0.0);
}

TEST(Metrics, AddOfARotation) {
  // 180 degrees about z moves (x, y, z) to (-x, -y, z): the distance is 2 |(x, y)|.
  ModelPoints m({{1, 0, 0}, {0, 2, 7}, {0, 0, 3}});
  Pose r;
  r.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(add_distance(m, Pose{}, r), (2.0 + 4.0 + 0.0) / 3.0, 1e-12);
}

TEST(Metrics, AddsTakesTheNearestEstimatedPoint) {
  // Points 0 and 1 on x; the estimate is shifted by 0.4: gt 0 -> est 0.4 (0.4), gt 1 -> est 1.4
  // (0.4) -> 0.4. Shifted by 0.6: gt 0 -> 0.6 (0.6), gt 1 -> 0.6 (0.4) -> 0.5; ADD is 0.6.
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0, 0}};
  ModelPoints m(pts);
  EXPECT_NEAR(adds_distance(m, Pose{}, translated(0.4, 0, 0)), 0.4, 1e-12);
  EXPECT_NEAR(adds_distance(m, Pose{}, translated(0.6, 0, 0)), 0.5, 1e-12);
  EXPECT_NEAR(adds_distance_brute_force(pts, Pose{}, translated(0.6, 0, 0)), 0.5, 1e-12);
  EXPECT_NEAR(add_distance(m, Pose{}, translated(0.6, 0, 0)), 0.6, 1e-12);
}

TEST(Metrics, AddsIsZeroForASymmetryAndAddIsNot) {
  // A square in the x-y plane rotated 90 degrees about z maps onto itself.
  ModelPoints m({{1, 1, 0}, {-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}});
  Pose r;
  r.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.t = Eigen::Vector3d(0.2, 0.3, 0.4);
  Pose gt;
  gt.t = r.t;
  EXPECT_NEAR(adds_distance(m, gt, r), 0.0, 1e-12);
  EXPECT_NEAR(add_distance(m, gt, r), 2.0, 1e-12);  // each corner moves to its neighbour
}

TEST(Metrics, AddsUsesGroundTruthPointsAsQueries) {
  // Points {0, 0.1, 1} on x, estimate shifted by 0.9 -> {0.9, 1.0, 1.9}. From each gt point to
  // the nearest estimated one: 0.9, 0.8, 0 -> 1.7 / 3. (The other direction would give
  // 0.1, 0, 0.9 -> 1.0 / 3.)
  ModelPoints m({{0, 0, 0}, {0.1, 0, 0}, {1, 0, 0}});
  EXPECT_NEAR(adds_distance(m, Pose{}, translated(0.9, 0, 0)), 1.7 / 3.0, 1e-12);
}

TEST(Metrics, NonOrthonormalEstimateFallsBackToBruteForce) {
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  ModelPoints m(pts);
  Pose est;
  est.R = Eigen::Vector3d(2, 1, 1).asDiagonal();  // a scale, not a rotation
  EXPECT_NEAR(adds_distance(m, Pose{}, est), adds_distance_brute_force(pts, Pose{}, est), 1e-12);
}

TEST(KdTree, NearestMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int n : {1, 2, 9, 100, 1000, 3001}) {
    std::vector<Eigen::Vector3d> pts(n);
    for (auto& p : pts)
      p = {u(rng), u(rng), u(rng) * 0.2};  // flat clouds exercise the split axis choice
    const KdTree tree(pts);
    for (int q = 0; q < 200; ++q) {
      const Eigen::Vector3d x(u(rng) * 1.5, u(rng) * 1.5, u(rng));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& p : pts)
        best = std::min(best, (p - x).squaredNorm());
      ASSERT_EQ(tree.nearest_squared(x), best) << "n " << n << " query " << q;
    }
  }
}

TEST(KdTree, DuplicatePointsAndEmpty) {
  const KdTree tree(std::vector<Eigen::Vector3d>(50, Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(tree.nearest_squared({1, 2, 4}), 1.0);
  EXPECT_TRUE(std::isinf(KdTree(std::vector<Eigen::Vector3d>{}).nearest_squared({0, 0, 0})));
}

TEST(Metrics, TreeAddsMatchesBruteForceOnRandomPoses) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts(700);
  for (auto& p : pts)
    p = {0.05 * u(rng), 0.03 * u(rng), 0.08 * u(rng)};
  ModelPoints m(pts);
  for (int k = 0; k < 20; ++k) {
    Pose gt, est;
    gt.R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    est.R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    gt.t = {0.1 * u(rng), 0.1 * u(rng), 0.8};
    est.t = gt.t + Eigen::Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    EXPECT_NEAR(adds_distance(m, gt, est), adds_distance_brute_force(pts, gt, est), 1e-12);
  }
}

}  // namespace
}  // namespace pvn3d
