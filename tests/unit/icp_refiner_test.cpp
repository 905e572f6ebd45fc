// ICP refinement: a perturbed pose gets closer to the truth; instances without
// model points stay as they were; bad input is refused.
#include <gtest/gtest.h>

#include <random>

#include "host/pose/icp_refiner.h"
#include "tests/support/device_test.h"
#include "tests/support/pose_scene.h"

namespace pvn3d::test {
namespace {

using pose::IcpRefiner;
using pose::InstancePoints;
using pose::InstancePose;

std::vector<Eigen::Vector3f> box_surface(const ObjectInfo& o, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  Eigen::Vector3f lo(1e9f, 1e9f, 1e9f), hi(-1e9f, -1e9f, -1e9f);
  for (const auto& c : o.corners)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3f q;
    for (int d = 0; d < 3; ++d)
      q[d] = lo[d] + (hi[d] - lo[d]) * u(rng);
    const int f = i % 6;
    q[f % 3] = f < 3 ? lo[f % 3] : hi[f % 3];
    pts.push_back(q);
  }
  return pts;
}

TEST_F(DeviceTest, IcpBringsAPerturbedPoseCloser) {
  const int classes = 4, n = 1024;
  std::vector<std::vector<Eigen::Vector3f>> models(classes);
  std::vector<ObjectInfo> objects;
  for (int c = 1; c < classes; ++c) {
    objects.push_back(box_object(c, 8));
    if (c != 3) models[c] = box_surface(objects.back(), 3000, c);
  }
  const pose::RigidTransform truth = make_pose(0.4, 1, -0.3, 50, {0.05, -0.02, 0.8});
  const pose::RigidTransform truth3 = make_pose(1, 0, 0, 20, {-0.1, 0.05, 0.9});

  // Observed: 600 points of class 2's surface under the truth (1 mm noise, 10 % strays within
  // 5 cm); 200 of class 3 (no model points).
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0, 0.001f);
  std::uniform_real_distribution<float> stray(-0.05f, 0.05f);
  const auto seen = box_surface(objects[1], 600, 99);
  InstancePoints ip;
  ip.per_class = 1;
  ip.points.assign(n * 4, 0.0f);
  ip.offsets = {0, 0, 0, 600, 800};
  for (int i = 0; i < 600; ++i) {
    Eigen::Vector3d q = truth.apply(seen[i].cast<double>());
    q += i % 10 == 0 ? Eigen::Vector3d(stray(rng), stray(rng), stray(rng))
                     : Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    for (int d = 0; d < 3; ++d)
      ip.points[i * 4 + d] = static_cast<float>(q[d]);
  }
  for (int i = 600; i < 800; ++i)
    for (int d = 0; d < 3; ++d)
      ip.points[i * 4 + d] = static_cast<float>(truth3.translation[d]);

  std::vector<InstancePose> poses(2);
  poses[0].class_id = 2;
  poses[0].pose = truth;
  poses[0].pose.rotation =
      truth.rotation * Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized());
  poses[0].pose.translation += Eigen::Vector3d(0.004, -0.003, 0.003);
  poses[1].class_id = 3;
  poses[1].pose = truth3;
  poses[1].pose.translation.x() += 0.01;
  const auto before = poses;

  IcpRefiner icp(ctx(), models, n, 1, {.iterations = 10, .max_distance = 0.02f});
  icp.refine(ip, poses);
  const double t0 = (before[0].pose.translation - truth.translation).norm() * 1000;
  const double r0 = pose::rotation_error_deg(before[0].pose.rotation, truth.rotation);
  const double t1 = (poses[0].pose.translation - truth.translation).norm() * 1000;
  const double r1 = pose::rotation_error_deg(poses[0].pose.rotation, truth.rotation);
  std::printf("[icp] before %.3f mm %.3f deg, after %.3f mm %.3f deg\n", t0, r0, t1, r1);
  EXPECT_LT(t1, 0.5 * t0);
  EXPECT_LT(r1, 0.5 * r0);
  EXPECT_LT(t1, 1.5);
  EXPECT_LT(r1, 1.0);
  // No model points for class 3: untouched.
  EXPECT_EQ(poses[1].pose.translation, before[1].pose.translation);

  InstancePoints wrong = ip;
  wrong.offsets.pop_back();
  EXPECT_THROW(icp.refine(wrong, poses), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d::test
