#include "bench/scene_cloud.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace pvn3d::bench {

namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFx = 1066.778, kFy = 1067.487, kCx = 312.9869, kCy = 241.3109;

struct Sphere {
  double x, y, z, r;
};

// Depth along the optical axis of the first surface pixel (u, v) sees.
double depth_at(int u, int v, const std::vector<Sphere>& spheres) {
  const double dx = (u - kCx) / kFx, dy = (v - kCy) / kFy;
  // Table: depth grows linearly from 0.7 m (bottom row) to 1.3 m (top row).
  double best = 0.7 + 0.6 * (kHeight - 1 - v) / (kHeight - 1);
  for (const Sphere& s : spheres) {
    // Ray t * (dx, dy, 1): |t d - c|^2 = r^2.
    const double a = dx * dx + dy * dy + 1.0;
    const double b = -2.0 * (dx * s.x + dy * s.y + s.z);
    const double c = s.x * s.x + s.y * s.y + s.z * s.z - s.r * s.r;
    const double disc = b * b - 4 * a * c;
    if (disc < 0) continue;
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

}  // namespace

std::vector<float> scene_cloud(int64_t n, uint32_t seed) {
  const int64_t pixels = int64_t{kWidth} * kHeight;
  if (n < 1 || n > pixels)
    throw std::invalid_argument("scene_cloud: n must be in 1.." + std::to_string(pixels));
  const std::vector<Sphere> spheres = {{-0.15, 0.05, 0.95, 0.06},
                                       {0.05, 0.02, 0.9, 0.09},
                                       {0.2, 0.08, 0.85, 0.05},
                                       {-0.05, -0.1, 1.1, 0.07},
                                       {0.12, -0.05, 1.0, 0.04}};
  // A random subset of the pixels, ascending (the official code shuffles a 0/1 mask).
  std::vector<int64_t> all(static_cast<size_t>(pixels));
  std::iota(all.begin(), all.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(static_cast<size_t>(n));
  std::sort(all.begin(), all.end());

  std::vector<float> xyz(static_cast<size_t>(3 * n));
  for (int64_t i = 0; i < n; ++i) {
    const int u = static_cast<int>(all[i] % kWidth), v = static_cast<int>(all[i] / kWidth);
    const double z = depth_at(u, v, spheres);
    xyz[i] = static_cast<float>((u - kCx) * z / kFx);
    xyz[n + i] = static_cast<float>((v - kCy) * z / kFy);
    xyz[2 * n + i] = static_cast<float>(z);
  }
  return xyz;
}

}  // namespace pvn3d::bench
