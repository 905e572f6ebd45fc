// knn_normals against a brute-force PCA (every query against every point of the cloud, double
// precision, Eigen's solver) on a 60 x 80 depth image of a plane, a sphere and a box: normals at
// every pixel of the full cloud and at sampled pixels, on the sampled cloud (a random subset, and
// a wrap-padded one with duplicates), and a few degenerate clouds. Full-cloud searches must also
// prove every result exact (stats[0] == 0).
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// knn_normals_clear, knn_member, knn_leaf_count, knn_leaf_fill, knn_node_boxes, knn_search and
// knn_normals (the scan's are tested by scan_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/io/camera_json.h"
#include "host/io/image_io.h"
#include "kernels/image_ops.h"
#include "kernels/knn_normals.h"
#include "kernels/sample_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/depth_scene.h"
#include "tests/support/device_test.h"
#include "tests/support/golden.h"
#include "tests/support/knn_check.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct Cloud {
  int64_t h, w;
  std::vector<float> xyz;
  std::array<float, kCameraWords> camera;
};

Cloud scene_cloud(int64_t h, int64_t w) {
  const DepthScene s = make_depth_scene(h, w, 21);
  const auto cam = camera_tensor(s.k, s.depth_scale);
  std::vector<float> raw(s.raw.begin(), s.raw.end());
  return {h, w, backproject_reference(depth_to_metres_reference(raw, cam), h, w, cam), cam};
}

void check(Context& ctx, const std::string& label, const Cloud& c,
           const std::vector<int32_t>& queries, const KnnNormalsOptions& opt) {
  const KnnRun run = run_knn_normals(ctx, c.xyz, c.h, c.w, queries, opt);
  auto got = run.normals;
  const std::vector<int32_t>& stats = run.stats;
  const auto want = knn_normals_reference(c.xyz, queries, c.h, c.w, opt);
  // Where the normal is perpendicular to the viewing ray (a silhouette), n . p is ~0 and its sign
  // -- hence the orientation -- is decided by rounding; PCL is no better. Accept either sign
  // there, and only there.
  const int64_t pixels = c.h * c.w, nq = static_cast<int64_t>(queries.size());
  int flipped = 0;
  for (int64_t i = 0; i < nq; ++i) {
    const int32_t q = queries[i];
    double dot = 0, norm = 0, same = 0;
    for (int k = 0; k < 3; ++k) {
      dot += want[k * nq + i] * c.xyz[k * pixels + q];
      norm += c.xyz[k * pixels + q] * c.xyz[k * pixels + q];
      same += want[k * nq + i] * got[k * nq + i];
    }
    if (norm > 0 && std::fabs(dot) < 1e-3 * std::sqrt(norm) && same < 0) {
      ++flipped;
      for (int k = 0; k < 3; ++k)
        got[k * nq + i] = -got[k * nq + i];
    }
  }
  PVN3D_EXPECT_CONFORMS(label, got, want);
  EXPECT_LE(flipped, nq / 1000 + 1) << label;
  EXPECT_EQ(stats[0], 0) << label << ": searches not proven exact";
  std::printf(
      "[knn_normals] %s: longest walk %d iterations, %d resumed, %d passes, %d silhouette "
      "normals of either sign\n",
      label.c_str(), stats[1], stats[2], stats[3], flipped);
}

TEST_F(DeviceTest, KnnNormalsFullCloudMatchesBruteForce) {
  const Cloud c = scene_cloud(60, 80);
  check(ctx(), "knn_normals_full_60x80_k50", c, all_pixels(60 * 80), {});
  check(ctx(), "knn_normals_full_60x80_k8", c, all_pixels(60 * 80), {.k = 8});
  const Cloud odd = scene_cloud(17, 23);
  check(ctx(), "knn_normals_full_17x23_k50", odd, all_pixels(17 * 23), {});
  // At sampled pixels only (what the Preprocessor asks for), repeats included.
  const auto s = sample_points_reference(c.xyz, random_sample_order(60 * 80, 5), 700, 0);
  check(ctx(), "knn_normals_full_60x80_at700", c, s.choose, {});
}

TEST_F(DeviceTest, KnnNormalsSampledCloudMatchesBruteForce) {
  const Cloud c = scene_cloud(60, 80);
  for (int64_t n : {int64_t{600}, int64_t{9000}}) {  // a subset; wrap-padded (duplicates)
    const auto s = sample_points_reference(c.xyz, random_sample_order(60 * 80, 4), n, 0);
    check(ctx(), "knn_normals_sampled_60x80_N" + std::to_string(n), c, s.choose, {.sampled = true});
  }
}

// Fewer than 3 points: zeros. Four points: a covariance of rank 2 or 3, still a normal. Nothing
// at all: zeros. Sampled: one point taken 60 times (all neighbours identical): zeros.
TEST_F(DeviceTest, KnnNormalsDegenerateClouds) {
  Cloud c{4, 5, std::vector<float>(3 * 20, 0.0f), camera_tensor({5, 5, 2, 1.5f}, 1)};
  auto put = [&](int q, float x, float y, float z) {
    c.xyz[q] = x;
    c.xyz[20 + q] = y;
    c.xyz[40 + q] = z;
  };
  check(ctx(), "knn_normals_empty", c, all_pixels(20), {});
  put(3, 0.1f, 0.0f, 1.0f);
  put(7, 0.2f, 0.1f, 1.1f);
  check(ctx(), "knn_normals_two_points", c, all_pixels(20), {});
  put(12, 0.0f, 0.2f, 1.3f);
  put(13, 0.1f, 0.3f, 0.9f);
  check(ctx(), "knn_normals_four_points", c, all_pixels(20), {});
  check(ctx(), "knn_normals_one_point_repeated", c, std::vector<int32_t>(60, 3), {.sampled = true});
}

// A real 160 x 120 synthetic frame (tests/data/knn_regression: `pvn3d synth --seed 3 --width 160
// --height 120`, frame 0) at the 1024 pixels the Preprocessor samples. Regression of the window
// search the op used before: on lavapipe a SIMD group shares one budget of 65535 loop iterations,
// and a lane whose window grew to radius ~90 used it up, silently cutting its neighbours' searches
// short (wrong normals at about 5 % of the points of such frames).
TEST_F(DeviceTest, KnnNormalsOnARealFrameMatchBruteForce) {
  const auto dir = test_data_dir("knn_regression");
  const Image16 depth = read_png16((dir / "depth.png").string());
  const CameraFile cam = read_camera_json((dir / "camera.json").string());
  const auto camera = camera_tensor({cam.fx, cam.fy, cam.cx, cam.cy}, *cam.units_per_metre);
  std::vector<float> raw(depth.data.begin(), depth.data.end());
  const int64_t h = depth.height, w = depth.width;
  const Cloud c{h, w, backproject_reference(depth_to_metres_reference(raw, camera), h, w, camera),
                camera};
  const auto s = sample_points_reference(c.xyz, random_sample_order(h * w, 0), 1024, 0);
  check(ctx(), "knn_normals_full_real_frame_at1024", c, s.choose, {});
}

}  // namespace
}  // namespace pvn3d::test
