// Synthetic head outputs from known poses, for the voting and fitting tests (docs/pvn3d-notes.md
// 6.8): points sampled on boxes posed in front of the
// camera, one-hot segmentation logits, keypoint offsets = point - keypoint (camera frame) and
// centre offsets = point - centre, optionally with Gaussian noise, outlier votes and mislabelled
// points; background points on a plane behind the objects.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "host/model_file.h"
#include "host/pose/kabsch.h"

namespace pvn3d::test {

struct PlacedObject {
  int class_id;
  pose::RigidTransform pose;  // object -> camera
  int points;
};

struct SceneNoise {
  float offset_sigma = 0;       // metres, per component, on every vote of an object point
  float outlier_fraction = 0;   // votes replaced by uniform offsets in a 0.6 m cube
  float mislabel_fraction = 0;  // object points labelled as another (present) class
};

struct PoseScene {
  int64_t n = 0;
  int classes = 0, keypoints = 0;
  std::vector<ObjectInfo> objects;  // classes 1..
  std::vector<float> xyz, seg, kp, ctr;
};

// A box of class c: half extents and an offset from the origin that differ per class, so that
// the centre (the mean of the corners) is not the origin and no two classes look alike. The
// keypoints are points on its surface, not symmetric.
inline ObjectInfo box_object(int c, int keypoints) {
  ObjectInfo o;
  o.name = "box_" + std::to_string(c);
  const Eigen::Vector3f half(0.03f + 0.01f * c, 0.025f + 0.005f * c, 0.04f);
  const Eigen::Vector3f shift(0.01f * c, -0.005f, 0.02f);
  int k = 0;
  for (float x : {-1.0f, 1.0f})
    for (float y : {-1.0f, 1.0f})
      for (float z : {-1.0f, 1.0f}) {
        const Eigen::Vector3f p = shift + half.cwiseProduct(Eigen::Vector3f(x, y, z));
        o.corners[k++] = {p.x(), p.y(), p.z()};
      }
  for (int i = 0; i < keypoints; ++i) {
    const auto& c8 = o.corners[i % 8];
    const float s = 0.6f + 0.05f * static_cast<float>(i);
    o.keypoints.push_back({c8[0] * s, c8[1] * (1.0f - 0.03f * i), c8[2] * 0.9f});
  }
  o.center = {shift.x(), shift.y(), shift.z()};
  o.radius = half.norm();
  o.diameter = 2 * o.radius;
  return o;
}

inline pose::RigidTransform make_pose(double ax, double ay, double az, double angle_deg,
                                      Eigen::Vector3d t) {
  pose::RigidTransform p;
  p.rotation = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, Eigen::Vector3d(ax, ay, az).normalized())
                   .toRotationMatrix();
  p.translation = t;
  return p;
}

inline PoseScene make_pose_scene(int classes, int keypoints, const std::vector<PlacedObject>& objs,
                                 int background, const SceneNoise& noise, uint32_t seed) {
  PoseScene s;
  s.classes = classes;
  s.keypoints = keypoints;
  for (int c = 1; c < classes; ++c)
    s.objects.push_back(box_object(c, keypoints));
  int64_t n = background;
  for (const auto& o : objs)
    n += o.points;
  s.n = n;
  s.xyz.assign(3 * n, 0);
  s.seg.assign(classes * n, 0);
  s.kp.assign(3 * keypoints * n, 0);
  s.ctr.assign(3 * n, 0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f), u(-1.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_int_distribution<int> face(0, 5);

  int64_t i = 0;
  auto put = [&](const Eigen::Vector3d& p, int label, const std::vector<Eigen::Vector3d>& kps,
                 const Eigen::Vector3d& centre, bool clean) {
    for (int c = 0; c < 3; ++c)
      s.xyz[c * n + i] = static_cast<float>(p[c]);
    s.seg[label * n + i] = 1.0f;
    auto vote = [&](const Eigen::Vector3d& target, float* out, int64_t stride) {
      Eigen::Vector3d off = p - target;
      if (!clean && u01(rng) < noise.outlier_fraction) {
        off = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      } else if (!clean) {
        off += noise.offset_sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      }
      for (int c = 0; c < 3; ++c)
        out[c * stride] = static_cast<float>(off[c]);
    };
    for (int k = 0; k < keypoints; ++k)
      vote(kps[k], &s.kp[(3 * k) * n + i], n);
    vote(centre, &s.ctr[i], n);
    ++i;
  };

  for (const auto& o : objs) {
    const ObjectInfo& info = s.objects[o.class_id - 1];
    Eigen::Vector3d lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
    for (const auto& c : info.corners)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min<double>(lo[d], c[d]);
        hi[d] = std::max<double>(hi[d], c[d]);
      }
    std::vector<Eigen::Vector3d> kps;
    for (const auto& k : info.keypoints)
      kps.push_back(o.pose.apply(Eigen::Vector3d(k[0], k[1], k[2])));
    const Eigen::Vector3d centre =
        o.pose.apply(Eigen::Vector3d(info.center[0], info.center[1], info.center[2]));
    for (int j = 0; j < o.points; ++j) {
      // Uniform on the six faces (by face, near enough for a test).
      const int f = face(rng);
      Eigen::Vector3d q;
      for (int d = 0; d < 3; ++d)
        q[d] = lo[d] + (hi[d] - lo[d]) * u01(rng);
      q[f % 3] = f < 3 ? lo[f % 3] : hi[f % 3];
      int label = o.class_id;
      if (u01(rng) < noise.mislabel_fraction && !objs.empty()) {
        label = objs[std::uniform_int_distribution<size_t>(0, objs.size() - 1)(rng)].class_id;
      }
      put(o.pose.apply(q), label, kps, centre, false);
    }
  }
  for (int j = 0; j < background; ++j) {
    const Eigen::Vector3d p(0.6 * u(rng), 0.4 * u(rng), 1.3 + 0.01 * u(rng));
    std::vector<Eigen::Vector3d> kps;
    for (int k = 0; k < keypoints; ++k)
      kps.push_back(p + 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    put(p, 0, kps, p + 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng)), true);
  }
  return s;
}

}  // namespace pvn3d::test
