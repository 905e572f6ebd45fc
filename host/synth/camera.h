// The pinhole camera of the synthetic datasets (OpenCV convention: x right, y down, z forward;
// pixel (u, v) integers are pixel centres; u = fx x / z + cx).
#pragma once

#include <Eigen/Core>

namespace pvn3d::synth {

struct PinholeCamera {
  int width = 640, height = 480;
  double fx = 1066.778, fy = 1067.487, cx = 312.9869, cy = 241.3109;  // YCB-Video K1
  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
};

// YCB-Video's K1 (docs/pvn3d-notes.md 3.1) for 640 x 480, scaled to another image size so the
// field of view stays the same.
inline PinholeCamera ycb_k1_camera(int width, int height) {
  PinholeCamera c;
  const double sx = width / 640.0, sy = height / 480.0;
  c.width = width;
  c.height = height;
  c.fx *= sx;
  c.cx = (c.cx + 0.5) * sx - 0.5;  // pixel centres stay pixel centres
  c.fy *= sy;
  c.cy = (c.cy + 0.5) * sy - 0.5;
  return c;
}

}  // namespace pvn3d::synth
