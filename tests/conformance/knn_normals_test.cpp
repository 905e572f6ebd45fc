// knn_normals against a brute-force PCA (every point against every point, double precision,
// Eigen's solver) on a 60 x 80 depth image of a plane, a sphere and a box: the full cloud, the
// sampled cloud (a random subset, and a wrap-padded one with duplicates), a few degenerate ones.
// The search must also prove every result exact (stats[0] == 0).
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/image_ops.h"
#include "kernels/knn_normals.h"
#include "kernels/sample_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/depth_scene.h"
#include "tests/support/device_test.h"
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

std::vector<float> run_normals(Context& ctx, const Cloud& c, const std::vector<int32_t>& member,
                               const KnnNormalsOptions& opt, std::vector<int32_t>* stats) {
  Graph g;
  auto n = add_knn_normals(g, "normals", g.input("xyz", f32({3, c.h, c.w})),
                           g.input("member", i32({c.h * c.w})),
                           g.input("camera", f32({kCameraWords})), opt);
  g.output("normals", n.normals);
  g.output("stats", n.stats);
  Plan plan(ctx, g);
  plan.set_input("xyz", c.xyz);
  plan.set_input("member", member);
  plan.set_input("camera", c.camera);
  plan.run();
  *stats = output_i32(plan, "stats");
  return plan.output("normals");
}

void check(Context& ctx, const std::string& label, const Cloud& c,
           const std::vector<int32_t>& member, const KnnNormalsOptions& opt) {
  std::vector<int32_t> stats;
  auto got = run_normals(ctx, c, member, opt, &stats);
  const auto want = knn_normals_reference(c.xyz, member, c.h, c.w, opt);
  // Where the normal is perpendicular to the viewing ray (a silhouette), n . p is ~0 and its sign
  // -- hence the orientation -- is decided by rounding; PCL is no better. Accept either sign
  // there, and only there.
  const int64_t pixels = c.h * c.w;
  int flipped = 0;
  for (int64_t q = 0; q < pixels; ++q) {
    double dot = 0, norm = 0, same = 0;
    for (int k = 0; k < 3; ++k) {
      dot += want[k * pixels + q] * c.xyz[k * pixels + q];
      norm += c.xyz[k * pixels + q] * c.xyz[k * pixels + q];
      same += want[k * pixels + q] * got[k * pixels + q];
    }
    if (norm > 0 && std::fabs(dot) < 1e-3 * std::sqrt(norm) && same < 0) {
      ++flipped;
      for (int k = 0; k < 3; ++k)
        got[k * pixels + q] = -got[k * pixels + q];
    }
  }
  PVN3D_EXPECT_CONFORMS(label, got, want);
  EXPECT_LE(flipped, pixels / 1000 + 1) << label;
  EXPECT_EQ(stats[0], 0) << label << ": searches not proven exact";
  std::printf("[knn_normals] %s: largest window radius %d, %d silhouette normals of either sign\n",
              label.c_str(), stats[1], flipped);
}

TEST_F(DeviceTest, KnnNormalsFullCloudMatchesBruteForce) {
  const Cloud c = scene_cloud(60, 80);
  check(ctx(), "knn_normals_full_60x80_k50", c, std::vector<int32_t>(60 * 80, 0), {});
  check(ctx(), "knn_normals_full_60x80_k8", c, std::vector<int32_t>(60 * 80, 0), {.k = 8});
  const Cloud odd = scene_cloud(17, 23);
  check(ctx(), "knn_normals_full_17x23_k50", odd, std::vector<int32_t>(17 * 23, 0), {});
}

TEST_F(DeviceTest, KnnNormalsSampledCloudMatchesBruteForce) {
  const Cloud c = scene_cloud(60, 80);
  for (int64_t n : {int64_t{600}, int64_t{9000}}) {  // a subset; wrap-padded (duplicates)
    const auto s = sample_points_reference(c.xyz, random_sample_order(60 * 80, 4), n, 0);
    KnnNormalsOptions opt;
    opt.sampled = true;
    opt.density = std::min(1.0, double(n) / (60 * 80));
    check(ctx(), "knn_normals_sampled_60x80_N" + std::to_string(n), c, s.member, opt);
  }
}

// Fewer than 3 points: zeros. Two coincident points and one more: a line's covariance, still a
// normal. Nothing at all: zeros.
TEST_F(DeviceTest, KnnNormalsDegenerateClouds) {
  Cloud c{4, 5, std::vector<float>(3 * 20, 0.0f), camera_tensor({5, 5, 2, 1.5f}, 1)};
  auto put = [&](int q, float x, float y, float z) {
    c.xyz[q] = x;
    c.xyz[20 + q] = y;
    c.xyz[40 + q] = z;
  };
  check(ctx(), "knn_normals_empty", c, std::vector<int32_t>(20, 0), {});
  put(3, 0.1f, 0.0f, 1.0f);
  put(7, 0.2f, 0.1f, 1.1f);
  check(ctx(), "knn_normals_two_points", c, std::vector<int32_t>(20, 0), {});
  put(12, 0.0f, 0.2f, 1.3f);
  put(13, 0.1f, 0.3f, 0.9f);
  check(ctx(), "knn_normals_four_points", c, std::vector<int32_t>(20, 0), {});
  // Sampled: one point taken 60 times (all neighbours identical): zeros.
  std::vector<int32_t> member(20, 0);
  member[3] = 60;
  check(ctx(), "knn_normals_one_point_repeated", c, member, {.sampled = true, .density = 0.05});
}

}  // namespace
}  // namespace pvn3d::test
