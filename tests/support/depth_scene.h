// A small synthetic depth image for the preprocessing tests: a tilted plane behind a sphere and
// a rotated box, ray-cast through pinhole intrinsics, stored as u16 millimetres like a depth
// camera's PNG, with scattered holes and a missing patch.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/camera.h"

namespace pvn3d::test {

struct DepthScene {
  int64_t height = 0, width = 0;
  kernels::Intrinsics k;
  float depth_scale = 1000.0f;  // raw units (mm) per metre
  std::vector<uint16_t> raw;    // [H, W]
};

inline DepthScene make_depth_scene(int64_t height, int64_t width, uint32_t seed,
                                   double hole_fraction = 0.03) {
  DepthScene s;
  s.height = height;
  s.width = width;
  s.k = {0.9f * static_cast<float>(width), 0.9f * static_cast<float>(width),
         0.5f * static_cast<float>(width) - 0.3f, 0.5f * static_cast<float>(height) + 0.2f};
  s.raw.assign(height * width, 0);
  const Eigen::Vector3d sphere(0.07, -0.02, 0.75);
  const double radius = 0.11;
  const Eigen::Matrix3d box_r =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d box_c(-0.16, 0.07, 0.7), box_half(0.06, 0.05, 0.07);
  const Eigen::Vector3d plane_n = Eigen::Vector3d(0.2, -0.3, -1).normalized();
  const double plane_d = 1.1;  // n . x = -plane_d
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int64_t v = 0; v < height; ++v) {
    for (int64_t u = 0; u < width; ++u) {
      const Eigen::Vector3d d((u - s.k.cx) / s.k.fx, (v - s.k.cy) / s.k.fy, 1.0);
      double t = plane_n.dot(d) != 0 ? -plane_d / plane_n.dot(d) : 1e9;
      // Sphere.
      const double b = d.dot(sphere), c = sphere.squaredNorm() - radius * radius, a = d.dot(d);
      const double disc = b * b - a * c;
      if (disc >= 0) t = std::min(t, (b - std::sqrt(disc)) / a);
      // Box, slab test in its frame.
      const Eigen::Vector3d o = box_r.transpose() * (-box_c), dir = box_r.transpose() * d;
      double t0 = 0, t1 = 1e9;
      for (int i = 0; i < 3; ++i) {
        const double inv = 1.0 / dir[i];
        double ta = (-box_half[i] - o[i]) * inv, tb = (box_half[i] - o[i]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1) t = std::min(t, t0);
      const double z = t * d.z();
      const bool patch = u > width * 0.7 && u < width * 0.8 && v > height * 0.6;
      if (z > 0 && z < 3 && !patch && u01(rng) >= hole_fraction)
        s.raw[v * width + u] = static_cast<uint16_t>(std::lround(z * s.depth_scale));
    }
  }
  return s;
}

}  // namespace pvn3d::test
