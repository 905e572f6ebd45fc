// Synthetic depth frames for the tracker's tests: boxes posed in front of the camera and a tilted
// background plane, ray-cast exactly through pinhole intrinsics (a pixel's ray through its centre,
// OpenCV's convention), stored as u16 depth like a depth camera's PNG; and the boxes' surface
// points with their face normals, the model points the tracker fits.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "kernels/camera.h"

namespace pvn3d::test {

struct TrackBox {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // object -> camera
  Eigen::Vector3d translation = Eigen::Vector3d(0, 0, 0.8);
  Eigen::Vector3d half = Eigen::Vector3d(0.05, 0.035, 0.025);  // half sizes, metres
};

struct TrackFrame {
  int width = 0, height = 0;
  kernels::Intrinsics k;
  float depth_scale = 10000.0f;  // raw units per metre
  std::vector<uint16_t> depth;   // [H, W], 0 = no measurement
};

inline kernels::Intrinsics track_intrinsics(int width, int height) {
  return {1.1f * static_cast<float>(width), 1.1f * static_cast<float>(width),
          0.5f * static_cast<float>(width) - 0.3f, 0.5f * static_cast<float>(height) + 0.2f};
}

// Distance along `dir` from the camera centre to box b (in its frame a slab test), or infinity.
inline double ray_box(const Eigen::Vector3d& dir, const TrackBox& b) {
  const Eigen::Vector3d o = b.rotation.transpose() * (-b.translation);
  const Eigen::Vector3d d = b.rotation.transpose() * dir;
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(o[i]) > b.half[i]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (-b.half[i] - o[i]) / d[i], t1 = (b.half[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return lo <= hi && lo > 0 ? lo : std::numeric_limits<double>::infinity();
}

// `background`: a plane about 1.2 m away behind the boxes; `hole_fraction` of the pixels get no
// depth (seeded by `seed`).
inline TrackFrame render_track_frame(int width, int height, const std::vector<TrackBox>& boxes,
                                     bool background = true, double hole_fraction = 0.0,
                                     uint32_t seed = 1) {
  TrackFrame f;
  f.width = width;
  f.height = height;
  f.k = track_intrinsics(width, height);
  f.depth.assign(static_cast<size_t>(width) * height, 0);
  const Eigen::Vector3d plane_n = Eigen::Vector3d(0.15, -0.2, -1).normalized();
  const double plane_d = 1.2;  // n . x = -plane_d
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector3d dir((x - f.k.cx) / f.k.fx, (y - f.k.cy) / f.k.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();
      for (const TrackBox& b : boxes)
        best = std::min(best, ray_box(dir, b));
      if (background && std::isinf(best)) {
        const double denom = plane_n.dot(dir);
        if (denom < 0) best = -plane_d / denom;
      }
      if (std::isinf(best) || u01(rng) < hole_fraction) continue;
      const double z = best * dir.z() * f.depth_scale;  // depth is z, not range
      if (z < 65535) f.depth[static_cast<size_t>(y) * width + x] = static_cast<uint16_t>(z + 0.5);
    }
  return f;
}

// Points on the box's six faces, `per_side` x `per_side` per face (cell centres), each with its
// face's outward normal: x y z nx ny nz in the object frame.
inline std::vector<std::array<float, 6>> box_model_points(const Eigen::Vector3d& half,
                                                          int per_side) {
  std::vector<std::array<float, 6>> out;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < per_side; ++i)
        for (int j = 0; j < per_side; ++j) {
          Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
          p[axis] = sign * half[axis];
          p[a] = ((i + 0.5) / per_side * 2 - 1) * half[a];
          p[b] = ((j + 0.5) / per_side * 2 - 1) * half[b];
          n[axis] = sign;
          out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z()), static_cast<float>(n.x()),
                         static_cast<float>(n.y()), static_cast<float>(n.z())});
        }
    }
  return out;
}

}  // namespace pvn3d::test
