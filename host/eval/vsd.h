// Visible Surface Discrepancy (Hodan et al., ECCV 2018) as the BOP toolkit's pose_error.vsd
// computes it, with our own depth rasteriser (host/synth/rasterizer.h) in place of its OpenGL
// renderer:
//
//   depth of the model at the estimate and at the ground truth -> distance images (per pixel
//   |(x, y, z)|, misc.depth_im_to_dist_im_fast), the test depth likewise;
//   visible(gt)  = d_gt > 0 and (d_gt - d_test <= delta or d_test = 0)          ("bop19" mode)
//   visible(est) = d_est > 0 and (d_est - d_test <= delta or d_test = 0, or visible(gt));
//   e(tau) = (#{inter: |d_gt - d_est| / diameter >= tau} + #(union \ inter)) / #union, 1 when the
//   union is empty (and, as eval_calc_errors.py does, when the two poses' bounding-sphere
//   projections do not overlap).
//
// The toolkit's renderer is OpenGL, which samples pixel (c, r) at (c + 0.5, r + 0.5) in the
// coordinates of K (its projection maps K's u to the window coordinate u); ours samples at the
// integer pixel, so the model is drawn with cx - 0.5, cy - 0.5 to sample the same points. The
// distance images then use K itself, as the toolkit's do. The differences left are triangle edges
// through a pixel centre (OpenGL's fill rule, fixed-point vertices) and float rounding.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "host/eval/bop19.h"
#include "host/mesh/mesh.h"

namespace pvn3d::bop19 {

// A test image's depth in millimetres as the toolkit holds it: float32(raw) * float32(scale).
struct DepthMm {
  int width = 0, height = 0;
  std::vector<float> mm;  // 0 = no measurement
};
DepthMm depth_mm_from_raw(int width, int height, const std::vector<uint16_t>& raw,
                          double depth_scale);

class VsdRenderer {
 public:
  // `model` in millimetres (models_eval).
  explicit VsdRenderer(Mesh model);
  // Depth (mm, 0 where the model is not) of the model at `pose` for an image of the given size.
  std::vector<float> render(const PoseMm& pose, const Eigen::Matrix3d& K, int width,
                            int height) const;

 private:
  Mesh model_;
};

// One error per tau; `depth_gt` / `depth_est` from VsdRenderer::render.
std::vector<double> vsd(const DepthMm& test, const std::vector<float>& depth_est,
                        const std::vector<float>& depth_gt, const Eigen::Matrix3d& K,
                        double delta_mm, const std::vector<double>& taus, double diameter_mm);

// misc.overlapping_sphere_projections for spheres of `radius` at two centres (camera frame).
bool sphere_projections_overlap(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace pvn3d::bop19
