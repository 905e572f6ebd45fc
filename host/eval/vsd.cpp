#include "host/eval/vsd.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "host/synth/rasterizer.h"

namespace pvn3d::bop19 {

namespace {

// misc.depth_im_to_dist_im_fast at one pixel: float64 from the float32 depth, with
// (x - cx) / fx and (y - cy) / fy.
double distance(float depth, double px, double py) {
  const double d = depth;
  return std::sqrt((px * d) * (px * d) + (py * d) * (py * d) + d * d);
}

// visibility._estimate_visib_mask, "bop19": the difference in float32 as numpy takes it.
bool visible(double d_model, double d_test, double delta) {
  const float diff = static_cast<float>(d_model) - static_cast<float>(d_test);
  return (diff <= delta || d_test == 0) && d_model > 0;
}

}  // namespace

DepthMm depth_mm_from_raw(int width, int height, const std::vector<uint16_t>& raw,
                          double depth_scale) {
  if (raw.size() != static_cast<size_t>(width) * height) {
    throw std::invalid_argument("depth_mm_from_raw: size mismatch");
  }
  DepthMm d{width, height, std::vector<float>(raw.size())};
  const float scale = static_cast<float>(depth_scale);
  for (size_t i = 0; i < raw.size(); ++i)
    d.mm[i] = static_cast<float>(raw[i]) * scale;
  return d;
}

VsdRenderer::VsdRenderer(Mesh model) : model_(std::move(model)) {
  if (model_.triangles.empty()) throw std::invalid_argument("VsdRenderer: the model has no faces");
}

std::vector<float> VsdRenderer::render(const PoseMm& pose, const Eigen::Matrix3d& K, int width,
                                       int height) const {
  synth::PinholeCamera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = K(0, 0);
  cam.fy = K(1, 1);
  cam.cx = K(0, 2) - 0.5;  // OpenGL's pixel centres (see the header)
  cam.cy = K(1, 2) - 0.5;
  std::vector<float> depth(static_cast<size_t>(width) * height,
                           std::numeric_limits<float>::infinity());
  synth::rasterize_depth(cam, model_, pose.R.cast<float>(), pose.t.cast<float>(), depth);
  for (float& z : depth)
    if (!std::isfinite(z)) z = 0;
  return depth;
}

std::vector<double> vsd(const DepthMm& test, const std::vector<float>& depth_est,
                        const std::vector<float>& depth_gt, const Eigen::Matrix3d& K, double delta,
                        const std::vector<double>& taus, double diameter) {
  const int w = test.width, h = test.height;
  const size_t n = static_cast<size_t>(w) * h;
  if (depth_est.size() != n || depth_gt.size() != n || test.mm.size() != n) {
    throw std::invalid_argument("vsd: depth images of different sizes");
  }
  size_t union_count = 0, inter_count = 0;
  std::vector<double> dists;
  for (int y = 0; y < h; ++y) {
    const double py = (y - K(1, 2)) / K(1, 1);
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!(depth_gt[i] > 0) && !(depth_est[i] > 0)) continue;  // in neither silhouette
      const double px = (x - K(0, 2)) / K(0, 0);
      const double dt = distance(test.mm[i], px, py), dg = distance(depth_gt[i], px, py),
                   de = distance(depth_est[i], px, py);
      const bool vg = visible(dg, dt, delta);
      const bool ve = visible(de, dt, delta) || (vg && de > 0);
      if (!vg && !ve) continue;
      ++union_count;
      if (vg && ve) {
        ++inter_count;
        dists.push_back(std::abs(dg - de) / diameter);
      }
    }
  }
  std::vector<double> errors;
  for (double tau : taus) {
    if (union_count == 0) {
      errors.push_back(1.0);
      continue;
    }
    size_t costs = 0;
    for (double d : dists)
      costs += d >= tau;
    errors.push_back(static_cast<double>(costs + (union_count - inter_count)) /
                     static_cast<double>(union_count));
  }
  return errors;
}

bool sphere_projections_overlap(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.z() == 0 || b.z() == 0) return false;
  const Eigen::Vector2d pa = (a / a.z()).head<2>(), pb = (b / b.z()).head<2>();
  return (pa - pb).norm() < radius * (1.0 / a.z() + 1.0 / b.z());
}

}  // namespace pvn3d::bop19
