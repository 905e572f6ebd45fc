// knn_normals on real-scale frames (tests/support/real_depth_scene.h: 640 x 480, range to 5 m,
// depth edges, holes, isolated fragments and flying pixels, quantised and duplicate depths)
// against the exact k-d tree reference, in both modes: normals at the N = 12288 pixels the
// Preprocessor samples (full cloud: YCB; the sampled cloud itself: LineMOD), and at every pixel
// of the isolated fragments (the searches that reach farthest). On lavapipe of Mesa 22.3 this is
// also the loop-budget test of the op (docs/developing.md, "The loop budget"): a search cut
// short by the budget gives a wrong normal here.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/camera.h"
#include "kernels/sample_points.h"
#include "tests/support/device_test.h"
#include "tests/support/knn_check.h"
#include "tests/support/real_depth_scene.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

// The longest walk the structure allows: every point of the cloud at the same distance from the
// query (a sphere around it, seen from inside), so no box can be skipped and the K nearest are
// decided by rounding and pixel order. On a device with a loop budget the walk needs every pass
// the op records for this size: a bound computed too low leaves it unfinished or wrong here.
std::vector<float> sphere_around_centre(int64_t h, int64_t w, const Intrinsics& k,
                                        int32_t* centre) {
  const int64_t cu = w / 2, cv = h / 2;
  *centre = static_cast<int32_t>(cv * w + cu);
  const double z0 = 1.0, radius = 0.6;
  const double cx = (cu - k.cx) / k.fx * z0, cy = (cv - k.cy) / k.fy * z0;
  std::vector<float> xyz(3 * h * w, 0.0f);
  for (int64_t v = 0; v < h; ++v) {
    for (int64_t u = 0; u < w; ++u) {
      const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy;
      double z = z0;
      if (u != cu || v != cv) {
        // |z (dx, dy, 1) - c| = radius, the far root.
        const double a = dx * dx + dy * dy + 1, b = dx * cx + dy * cy + z0;
        const double c = cx * cx + cy * cy + z0 * z0 - radius * radius;
        z = (b + std::sqrt(b * b - a * c)) / a;
      }
      const int64_t i = v * w + u;
      xyz[i] = static_cast<float>(dx * z);
      xyz[h * w + i] = static_cast<float>(dy * z);
      xyz[2 * h * w + i] = static_cast<float>(z);
    }
  }
  return xyz;
}

TEST_F(DeviceTest, KnnNormalsLongestWalk) {
  const int64_t h = 120, w = 160;
  const Intrinsics k{150, 150, 79.5f, 59.5f};
  int32_t centre = 0;
  const auto xyz = sphere_around_centre(h, w, k, &centre);
  std::vector<int32_t> queries = {centre, 0, static_cast<int32_t>(h * w - 1), centre + 17};
  expect_knn_normals_exact(ctx(), "sphere_160x120_full", xyz, h, w, queries, {});
  // The sampled cloud: every pixel once, the centre twice more (wrap-padding's repeats).
  std::vector<int32_t> all = all_pixels(h * w);
  all.push_back(centre);
  all.push_back(centre);
  expect_knn_normals_exact(ctx(), "sphere_160x120_sampled", xyz, h, w, all, {.sampled = true});
  // A small budget splits even short walks over many dispatches: the resumed walk is exercised
  // on every device.
  expect_knn_normals_exact(ctx(), "sphere_160x120_full_budget3000", xyz, h, w, queries,
                           {.loop_budget = 3000});
}

TEST_F(DeviceTest, KnnNormalsRealScale640x480) {
  const RealDepthScene s = make_real_depth_scene(480, 640, 11);
  const auto xyz = real_scene_points(s);
  const auto sample = sample_points_reference(xyz, random_sample_order(480 * 640, 2), 12288, 0);
  expect_knn_normals_exact(ctx(), "real_640x480_full_at12288", xyz, 480, 640, sample.choose, {});
  expect_knn_normals_exact(ctx(), "real_640x480_full_isolated", xyz, 480, 640, s.isolated, {});
  expect_knn_normals_exact(ctx(), "real_640x480_sampled_N12288", xyz, 480, 640, sample.choose,
                           {.sampled = true});
}

}  // namespace
}  // namespace pvn3d::test
