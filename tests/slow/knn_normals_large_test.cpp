// knn_normals on an odd large frame (1283 x 719, tests/support/real_depth_scene.h: range to 5 m,
// depth edges, holes, isolated fragments, flying pixels, quantised depths) against the exact k-d
// tree reference, both clouds: the 12288 sampled pixels, every pixel of the isolated fragments,
// and a sampled cloud of 30000. On lavapipe of Mesa 22.3 the full-cloud walk is split over ~180
// dispatches here (the longest walk a 922k-pixel frame allows).
#include <gtest/gtest.h>

#include "kernels/sample_points.h"
#include "tests/support/device_test.h"
#include "tests/support/knn_check.h"
#include "tests/support/real_depth_scene.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

TEST_F(DeviceTest, KnnNormalsRealScale1283x719) {
  const int64_t h = 719, w = 1283;
  const RealDepthScene s = make_real_depth_scene(h, w, 23);
  const auto xyz = real_scene_points(s);
  const auto sample = sample_points_reference(xyz, random_sample_order(h * w, 6), 12288, 0);
  expect_knn_normals_exact(ctx(), "real_1283x719_full_at12288", xyz, h, w, sample.choose, {});
  expect_knn_normals_exact(ctx(), "real_1283x719_full_isolated", xyz, h, w, s.isolated, {});
  expect_knn_normals_exact(ctx(), "real_1283x719_sampled_N12288", xyz, h, w, sample.choose,
                           {.sampled = true});
  const auto more = sample_points_reference(xyz, random_sample_order(h * w, 7), 30000, 0);
  expect_knn_normals_exact(ctx(), "real_1283x719_sampled_N30000", xyz, h, w, more.choose,
                           {.sampled = true});
}

}  // namespace
}  // namespace pvn3d::test
