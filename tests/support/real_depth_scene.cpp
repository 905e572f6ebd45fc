#include "tests/support/real_depth_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "kernels/image_ops.h"

namespace pvn3d::test {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kNone = std::numeric_limits<double>::infinity();

struct Box {
  Matrix3d r;  // object to camera
  Vector3d c, half;
};
struct Sphere {
  Vector3d c;
  double radius;
};
struct Pole {  // vertical cylinder between y0 and y1
  double x, z, radius, y0, y1;
};
struct Patch {       // a small square facing the camera, tilted
  Vector3d c, u, v;  // centre and half-edge vectors
};

double hit_plane(const Vector3d& d, const Vector3d& n, double offset) {  // n . x = offset
  const double nd = n.dot(d);
  if (std::fabs(nd) < 1e-12) return kNone;
  const double t = offset / nd;
  return t > 0 ? t : kNone;
}

double hit_box(const Vector3d& d, const Box& b) {
  const Vector3d o = b.r.transpose() * (-b.c), dir = b.r.transpose() * d;
  double t0 = 0, t1 = kNone;
  for (int i = 0; i < 3; ++i) {
    const double inv = 1.0 / dir[i];
    double ta = (-b.half[i] - o[i]) * inv, tb = (b.half[i] - o[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t0 > 0 ? t0 : kNone;
}

double hit_sphere(const Vector3d& d, const Sphere& s) {
  const double a = d.dot(d), b = d.dot(s.c), c = s.c.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - a * c;
  if (disc < 0) return kNone;
  const double t = (b - std::sqrt(disc)) / a;
  return t > 0 ? t : kNone;
}

double hit_pole(const Vector3d& d, const Pole& p) {
  // (t dx - x)^2 + (t dz - z)^2 = r^2
  const double a = d.x() * d.x() + d.z() * d.z();
  const double b = d.x() * p.x + d.z() * p.z;
  const double c = p.x * p.x + p.z * p.z - p.radius * p.radius;
  const double disc = b * b - a * c;
  if (disc < 0) return kNone;
  const double t = (b - std::sqrt(disc)) / a;
  const double y = t * d.y();
  return t > 0 && y >= p.y0 && y <= p.y1 ? t : kNone;
}

double hit_patch(const Vector3d& d, const Patch& p) {
  const Vector3d n = p.u.cross(p.v);
  const double t = hit_plane(d, n, n.dot(p.c));
  if (t == kNone) return kNone;
  const Vector3d q = t * d - p.c;
  const double a = q.dot(p.u) / p.u.squaredNorm(), b = q.dot(p.v) / p.v.squaredNorm();
  return std::fabs(a) <= 1 && std::fabs(b) <= 1 ? t : kNone;
}

Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const Vector3d axis = Vector3d(g(rng), g(rng), g(rng)).normalized();
  std::uniform_real_distribution<double> angle(0, 3.14159);
  return Eigen::AngleAxisd(angle(rng), axis).toRotationMatrix();
}

}  // namespace

RealDepthScene make_real_depth_scene(int64_t height, int64_t width, uint32_t seed) {
  RealDepthScene s;
  s.height = height;
  s.width = width;
  // YCB-Video's K1, scaled to the image.
  const double sx = width / 640.0, sy = height / 480.0;
  s.k = {static_cast<float>(1066.778 * sx), static_cast<float>(1067.487 * sy),
         static_cast<float>(312.9869 * sx), static_cast<float>(241.3109 * sy)};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };

  // Background: a slanted wall 4-5.3 m away (cut at 5 m: beyond it nothing is measured) and a
  // floor 0.8 m below the camera.
  const Vector3d wall_n = Vector3d(0.25, 0.05, -1).normalized();
  const double wall_offset = wall_n.dot(Vector3d(0, 0, 4.6));
  const Vector3d floor_n(0, -1, 0);
  const double floor_offset = -0.8;
  std::vector<Box> boxes;
  for (int i = 0; i < 7; ++i)
    boxes.push_back({random_rotation(rng), Vector3d(uni(-1.2, 1.2), uni(-0.5, 0.6), uni(0.5, 4)),
                     Vector3d(uni(0.03, 0.3), uni(0.03, 0.25), uni(0.03, 0.3))});
  // One box face-on to the camera: a large region of one depth.
  boxes.push_back({Matrix3d::Identity(), Vector3d(0.35, 0.05, 1.3), Vector3d(0.2, 0.15, 0.1)});
  std::vector<Sphere> spheres;
  for (int i = 0; i < 4; ++i)
    spheres.push_back({Vector3d(uni(-1, 1), uni(-0.4, 0.5), uni(0.4, 3.5)), uni(0.03, 0.2)});
  std::vector<Pole> poles;
  for (int i = 0; i < 4; ++i)
    poles.push_back({uni(-1.5, 1.5), uni(1, 4), uni(0.004, 0.02), uni(-1, -0.2), 0.8});
  // Isolated fragments: squares of ~1 to ~40 pixels at 0.5-3 m, far in front of everything.
  std::vector<Patch> patches;
  for (int i = 0; i < 40; ++i) {
    const double z = uni(0.5, 3);
    const Vector3d c(uni(-0.4, 0.4) * z, uni(-0.3, 0.3) * z, z);
    const double half = z / s.k.fx * uni(0.5, 3.5);  // 1 to 7 pixels across
    const Matrix3d r = random_rotation(rng);
    patches.push_back({c, half * (r * Vector3d(1, 0, 0) * 0.5 + Vector3d(0.8, 0, 0)),
                       half * (r * Vector3d(0, 1, 0) * 0.5 + Vector3d(0, 0.8, 0))});
  }

  std::vector<double> z(height * width, 0.0);
  std::vector<uint8_t> is_patch(height * width, 0);
  for (int64_t v = 0; v < height; ++v) {
    for (int64_t u = 0; u < width; ++u) {
      const Vector3d d((u - s.k.cx) / s.k.fx, (v - s.k.cy) / s.k.fy, 1.0);
      double t = std::min(hit_plane(d, wall_n, wall_offset), hit_plane(d, floor_n, floor_offset));
      for (const Box& b : boxes)
        t = std::min(t, hit_box(d, b));
      for (const Sphere& sp : spheres)
        t = std::min(t, hit_sphere(d, sp));
      for (const Pole& p : poles)
        t = std::min(t, hit_pole(d, p));
      bool patch = false;
      for (const Patch& p : patches) {
        const double tp = hit_patch(d, p);
        if (tp < t) t = tp, patch = true;
      }
      if (t == kNone) continue;
      z[v * width + u] = t;
      is_patch[v * width + u] = patch;
    }
  }

  // Flying pixels: where depth jumps by more than 0.3 m between neighbours, a pixel of the edge
  // sometimes measures a depth between the two surfaces.
  std::vector<double> measured = z;
  std::vector<uint8_t> flying(height * width, 0);
  for (int64_t v = 1; v + 1 < height; ++v) {
    for (int64_t u = 1; u + 1 < width; ++u) {
      const int64_t i = v * width + u;
      if (z[i] == 0) continue;
      const double right = z[i + 1], down = z[i + width];
      const double other = right > 0 && std::fabs(right - z[i]) > 0.3 ? right
                           : down > 0 && std::fabs(down - z[i]) > 0.3 ? down
                                                                      : 0;
      if (other > 0 && u01(rng) < 0.15) {
        measured[i] = z[i] + (other - z[i]) * uni(0.15, 0.85);
        flying[i] = 1;
      }
    }
  }

  // Holes: scattered pixels, clusters, and a missing band on the left (a stereo sensor's shadow).
  std::vector<uint8_t> hole(height * width, 0);
  for (int64_t i = 0; i < height * width; ++i)
    hole[i] = u01(rng) < 0.04;
  for (int c = 0; c < 25; ++c) {
    const int64_t cu = static_cast<int64_t>(uni(0, width)),
                  cv = static_cast<int64_t>(uni(0, height));
    const double r = uni(2, 0.03 * width);
    for (int64_t v = std::max<int64_t>(0, cv - r); v < std::min<int64_t>(height, cv + r + 1); ++v)
      for (int64_t u = std::max<int64_t>(0, cu - r); u < std::min<int64_t>(width, cu + r + 1); ++u)
        if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r) hole[v * width + u] = 1;
  }
  for (int64_t v = 0; v < height; ++v)
    for (int64_t u = 0; u < width / 40; ++u)
      hole[v * width + u] = 1;

  // Quantisation: a disparity step of 1/8 pixel at a 7.5 cm baseline (z = f b / disparity), then
  // whole millimetres; noise of 1.5 mm per metre^2 before it.
  const double fb = s.k.fx * 0.075;
  std::normal_distribution<double> noise(0, 1);
  s.raw.assign(height * width, 0);
  for (int64_t i = 0; i < height * width; ++i) {
    double d = measured[i];
    if (d <= 0 || hole[i] || d > 5.0) continue;
    d += noise(rng) * 0.0015 * d * d;
    const double disparity = std::round(fb / d * 8) / 8;
    d = fb / disparity;
    if (d > 5.0 || d < 0.2) continue;
    s.raw[i] = static_cast<uint16_t>(std::lround(d * s.depth_scale));
    if (is_patch[i] || flying[i]) s.isolated.push_back(static_cast<int32_t>(i));
  }
  return s;
}

std::vector<float> real_scene_points(const RealDepthScene& s) {
  const auto cam = kernels::camera_tensor(s.k, s.depth_scale);
  std::vector<float> raw(s.raw.begin(), s.raw.end());
  return kernels::backproject_reference(kernels::depth_to_metres_reference(raw, cam), s.height,
                                        s.width, cam);
}

}  // namespace pvn3d::test
