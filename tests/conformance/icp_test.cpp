// icp_correspond against its reference: matches exactly, sums within the conformance tolerance;
// instances without points, inactive poses, a class without model points.
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// icp_nearest and icp_sums.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "kernels/icp.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

// Runs icp_correspond on the device and its CPU reference on the same inputs, and checks them:
// matches exactly, sums within the conformance tolerance. Returns how many points matched.
int64_t check_icp_correspond(Context& ctx, const std::string& tag, std::span<const float> points,
                             std::span<const int32_t> offsets, std::span<const float> poses,
                             std::span<const float> model, std::span<const int32_t> counts,
                             int64_t classes, int64_t m, int per_class) {
  const int64_t n = static_cast<int64_t>(points.size() / 4);
  const int64_t slots = static_cast<int64_t>(offsets.size()) - 1;
  Graph g;
  auto t = kernels::add_icp_correspond(
      g, "icp", g.input("points", f32({n, 4})), g.input("offsets", i32({slots + 1})),
      g.input("poses", f32({slots, 16})), g.input("model", f32({classes, m, 4})),
      g.input("counts", i32({classes})), per_class);
  g.output("sums", t.sums);
  g.output("match", t.match);
  Plan plan(ctx, g);
  plan.set_input("points", points);
  plan.set_input("offsets", offsets);
  plan.set_input("poses", poses);
  plan.set_input("model", model);
  plan.set_input("counts", counts);
  plan.run();
  const auto want =
      kernels::icp_correspond_reference(points, offsets, poses, model, counts, per_class);
  PVN3D_EXPECT_EXACT(tag + ".match", output_i32(plan, "match"), want.match);
  PVN3D_EXPECT_CONFORMS(tag + ".sums", plan.output("sums"), want.sums);
  int64_t matched = 0;
  for (int32_t v : want.match)
    matched += v >= 0;
  return matched;
}

TEST_F(DeviceTest, IcpCorrespondMatchesReference) {
  const int per_class = 2, classes = 4, slots = classes * per_class;
  const int64_t n = 997, m = 301;
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  std::vector<float> model(classes * m * 4, 0.0f);
  std::vector<int32_t> counts = {0, 301, 0, 120};  // class 2 has no model points
  for (int c = 0; c < classes; ++c)
    for (int i = 0; i < counts[c]; ++i)
      for (int d = 0; d < 3; ++d)
        model[(c * m + i) * 4 + d] = u(rng);
  std::vector<int32_t> offsets = {0, 0, 0, 300, 300, 520, 520, 700, 960};  // slots 0,1,3,5 empty
  std::vector<float> poses(slots * 16, 0.0f);
  for (int s = 0; s < slots; ++s) {
    const Eigen::Matrix3f r =
        Eigen::AngleAxisf(0.3f * s, Eigen::Vector3f(1, 0.5f * s, 0.2f).normalized()).matrix();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        poses[s * 16 + 3 * i + j] = r(i, j);
    poses[s * 16 + 9] = 0.1f * s;
    poses[s * 16 + 10] = -0.05f;
    poses[s * 16 + 11] = 0.8f;
    poses[s * 16 + 12] = 0.02f;
    poses[s * 16 + 13] = s == 6 ? 0.0f : 1.0f;  // slot 6 inactive
  }
  // Observed points: model points of the instance's class under its pose, jittered; 40 more
  // slots past the last instance.
  std::vector<float> points(n * 4, 0.0f);
  for (int s = 0; s < slots; ++s) {
    const int c = s / per_class;
    for (int k = offsets[s]; k < offsets[s + 1]; ++k) {
      Eigen::Vector3f a(u(rng), u(rng), u(rng));
      if (counts[c] > 0) {
        const int i = static_cast<int>(rng() % counts[c]);
        a = Eigen::Vector3f(model[(c * m + i) * 4], model[(c * m + i) * 4 + 1],
                            model[(c * m + i) * 4 + 2]);
      }
      Eigen::Matrix3f r;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          r(i, j) = poses[s * 16 + 3 * i + j];
      const Eigen::Vector3f q =
          r * a + Eigen::Vector3f(poses[s * 16 + 9], poses[s * 16 + 10], poses[s * 16 + 11]) +
          0.2f * Eigen::Vector3f(u(rng), u(rng), u(rng));
      for (int d = 0; d < 3; ++d)
        points[k * 4 + d] = q[d];
    }
  }
  const int64_t matched = check_icp_correspond(ctx(), "icp_correspond", points, offsets, poses,
                                               model, counts, classes, m, per_class);
  EXPECT_GT(matched, 200);  // the test means something
}

// The largest model the op accepts (60000 points of one class) against N = 12288 observed points
// of two instances: icp_nearest's loop over the model is the longest a SIMD group runs there
// (docs/developing.md, "The loop budget").
TEST_F(DeviceTest, IcpCorrespondAtItsLargestModel) {
  const int per_class = 2, classes = 1, slots = 2;
  const int64_t n = 12288, m = 60000;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::vector<float> model(m * 4, 0.0f);
  for (int64_t i = 0; i < m; ++i)
    for (int d = 0; d < 3; ++d)
      model[i * 4 + d] = u(rng);
  std::vector<int32_t> counts = {static_cast<int32_t>(m)};
  std::vector<int32_t> offsets = {0, 6000, 12288};
  std::vector<float> poses(slots * 16, 0.0f);
  for (int s = 0; s < slots; ++s) {
    for (int i = 0; i < 3; ++i)
      poses[s * 16 + 4 * i] = 1.0f;  // identity rotation
    poses[s * 16 + 9] = 0.2f * s;
    poses[s * 16 + 11] = 1.0f;
    poses[s * 16 + 12] = 0.05f;
    poses[s * 16 + 13] = 1.0f;
  }
  std::vector<float> points(n * 4, 0.0f);
  for (int s = 0; s < slots; ++s)
    for (int k = offsets[s]; k < offsets[s + 1]; ++k) {
      const int64_t i = static_cast<int64_t>(rng() % m);
      for (int d = 0; d < 3; ++d)
        points[k * 4 + d] = model[i * 4 + d] + poses[s * 16 + 9 + d] + 0.3f * u(rng);
    }
  const int64_t matched =
      check_icp_correspond(ctx(), "icp_correspond_largest_model", points, offsets, poses, model,
                           counts, classes, m, per_class);
  EXPECT_GT(matched, n / 2);  // the test means something
}

}  // namespace
}  // namespace pvn3d::test
