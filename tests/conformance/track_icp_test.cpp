// The tracker's ICP ops against their CPU references (kernels/track_icp.h): track_normal_equations
// on ray-cast box scenes of odd and round sizes (objects with and without model normals, an
// inactive slot, a slot of an unknown class, a class of one model point, depth holes), and
// track_solve on the reference's systems, a singular one and a NaN one. Then the chain of both,
// run as the tracker runs it, must bring a perturbed pose back to the pose the scene was rendered
// with (an independent truth).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "kernels/camera.h"
#include "kernels/image_ops.h"
#include "kernels/track_icp.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/track_scene.h"

namespace pvn3d::test {
namespace {

using kernels::kTrackModelWords;
using kernels::kTrackPoseWords;
using kernels::kTrackSumWords;

struct TrackIcpCase {
  int width, height, per_side;
  double holes;
  bool model_normals = false;
  std::string name() const {
    return std::to_string(width) + "x" + std::to_string(height) + "_m" +
           std::to_string(6 * per_side * per_side) + (holes > 0 ? "_holes" : "") +
           (model_normals ? "_model_normals" : "");
  }
};
void PrintTo(const TrackIcpCase& c, std::ostream* os) {
  *os << c.name();
}

void put_pose(std::vector<float>& poses, int slot, const Eigen::Matrix3d& r,
              const Eigen::Vector3d& t, float active, float cls) {
  float* w = &poses[slot * kTrackPoseWords];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      w[3 * i + j] = static_cast<float>(r(i, j));
    w[9 + i] = static_cast<float>(t[i]);
  }
  w[12] = active;
  w[13] = cls;
}

// Model rows: class 0 one point, class 1 the box with normals, class 2 the box without.
struct ModelRows {
  std::vector<float> words;
  std::vector<int32_t> counts;
  int64_t stride = 0;
};
ModelRows make_model(const Eigen::Vector3d& half, int per_side) {
  const auto pts = box_model_points(half, per_side);
  ModelRows m;
  m.stride = static_cast<int64_t>(pts.size());
  m.words.assign(3 * m.stride * kTrackModelWords, 0.0f);
  m.counts = {1, static_cast<int32_t>(pts.size()), static_cast<int32_t>(pts.size())};
  for (int c = 0; c < 3; ++c)
    for (int64_t i = 0; i < m.counts[c]; ++i) {
      float* w = &m.words[(c * m.stride + i) * kTrackModelWords];
      for (int d = 0; d < 3; ++d) {
        w[d] = pts[i][d];
        w[4 + d] = pts[i][3 + d];
      }
      w[7] = c == 2 ? 0.0f : 1.0f;
    }
  return m;
}

kernels::TrackAssociation association(int width, int height) {
  kernels::TrackAssociation a;
  a.width = width;
  a.height = height;
  return a;
}

class TrackIcpConformance : public DeviceTest,
                            public ::testing::WithParamInterface<TrackIcpCase> {};

TEST_P(TrackIcpConformance, NormalEquationsAndSolveMatchReference) {
  const TrackIcpCase c = GetParam();
  TrackBox box;
  box.rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.4, 1, 0.3).normalized()).toRotationMatrix();
  box.translation = Eigen::Vector3d(0.01, -0.005, 0.6);
  const TrackFrame f = render_track_frame(c.width, c.height, {box}, true, c.holes, 3);
  const ModelRows model = make_model(box.half, c.per_side);
  const int slots = 5;
  std::vector<float> poses(slots * kTrackPoseWords, 0.0f);
  const Eigen::Matrix3d off =
      Eigen::AngleAxisd(0.03, Eigen::Vector3d(1, -0.5, 0.2).normalized()).toRotationMatrix();
  put_pose(poses, 0, off * box.rotation, box.translation + Eigen::Vector3d(0.004, -0.003, 0.005), 1,
           1);
  put_pose(poses, 1, box.rotation, box.translation + Eigen::Vector3d(-0.002, 0.001, -0.003), 1, 2);
  put_pose(poses, 2, box.rotation, box.translation, 0, 1);  // inactive
  put_pose(poses, 3, box.rotation, box.translation, 1, 7);  // no such class
  put_pose(poses, 4, box.rotation, box.translation, 1, 0);  // one model point
  const std::vector<int32_t> depth = kernels::pack_u16(f.depth);
  const auto camera = kernels::camera_tensor(f.k, f.depth_scale);
  kernels::TrackAssociation a = association(c.width, c.height);
  a.model_normals = c.model_normals;
  const kernels::TrackStep step;

  Graph g;
  const TensorId sums = kernels::add_track_normal_equations(
      g, "normal_equations", g.input("depth", i32({static_cast<int64_t>(depth.size())})),
      g.input("camera", f32({kernels::kCameraWords})), g.input("poses", f32({slots, 16})),
      g.input("model", f32({3, model.stride, kTrackModelWords})), g.input("counts", i32({3})), a);
  g.output("sums", sums);
  g.output("next",
           kernels::add_track_solve(g, "solve", g.input("solve_poses", f32({slots, 16})),
                                    g.input("solve_sums", f32({slots, kTrackSumWords})), step));
  Plan plan(ctx(), g);
  plan.set_input("depth", depth);
  plan.set_input("camera", camera);
  plan.set_input("poses", poses);
  plan.set_input("model", model.words);
  plan.set_input("counts", model.counts);
  const std::vector<float> want =
      kernels::track_normal_equations_reference(depth, camera, poses, model.words, model.counts, a);
  plan.set_input("solve_poses", poses);
  plan.set_input("solve_sums", want);  // the solve is checked on the reference's systems
  plan.run();
  PVN3D_EXPECT_CONFORMS(c.name() + ".sums", plan.output("sums"), want);
  PVN3D_EXPECT_CONFORMS(c.name() + ".next", plan.output("next"),
                        kernels::track_solve_reference(poses, want, step));
  // The cases mean something: where the box covers enough pixels, slot 0 has pairs to fit, and
  // the slots that must not contribute do not.
  if (c.width >= 100 && c.per_side > 1) {
    EXPECT_GT(want[kernels::kTrackInliers], 20);
    EXPECT_GT(want[kTrackSumWords + kernels::kTrackInliers], 20);
  }
  for (int s : {2, 3})
    for (int k = 0; k < kTrackSumWords; ++k)
      EXPECT_EQ(want[s * kTrackSumWords + k], 0.0f) << "slot " << s << " word " << k;
}

INSTANTIATE_TEST_SUITE_P(
    table, TrackIcpConformance,
    ::testing::Values(TrackIcpCase{17, 13, 1, 0.0}, TrackIcpCase{17, 13, 3, 0.1},
                      TrackIcpCase{129, 97, 5, 0.05}, TrackIcpCase{129, 97, 5, 0.05, true},
                      TrackIcpCase{640, 480, 13, 0.02, true}, TrackIcpCase{640, 480, 13, 0.0},
                      TrackIcpCase{640, 480, 40, 0.02}, TrackIcpCase{1, 1, 2, 0.0},
                      // the most model points the op accepts (60000): its longest loop
                      TrackIcpCase{640, 480, 100, 0.0}),
    [](const auto& info) { return info.param.name(); });

// A singular system (no curvature), a NaN system and too few inliers leave the pose as it was;
// a well-posed one matches the reference.
TEST_F(DeviceTest, TrackSolveKeepsPosesItCannotSolve) {
  const int slots = 4;
  std::vector<float> poses(slots * kTrackPoseWords, 0.0f);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  for (int s = 0; s < slots; ++s)
    put_pose(poses, s, r, Eigen::Vector3d(0.1 * s, 0, 0.7), 1, 1);
  std::vector<float> sums(slots * kTrackSumWords, 0.0f);
  for (int s = 0; s < slots; ++s)
    sums[s * kTrackSumWords + kernels::kTrackInliers] = 100;
  // Slot 0: zero system (singular). Slot 1: NaN. Slot 2: 5 inliers. Slot 3: 2 I x = -b.
  sums[1 * kTrackSumWords + 0] = std::numeric_limits<float>::quiet_NaN();
  sums[2 * kTrackSumWords + kernels::kTrackInliers] = 5;
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j, ++k) {
      if (i == j) sums[2 * kTrackSumWords + k] = 1;
      if (i == j) sums[3 * kTrackSumWords + k] = 2;
    }
  const float b[6] = {0.01f, -0.02f, 0.005f, 0.004f, -0.006f, 0.002f};
  for (int i = 0; i < 6; ++i)
    sums[3 * kTrackSumWords + kernels::kTrackAtb + i] = b[i];
  Graph g;
  g.output("next", kernels::add_track_solve(g, "solve", g.input("poses", f32({slots, 16})),
                                            g.input("sums", f32({slots, kTrackSumWords})), {}));
  const std::vector<float> got = run_graph(ctx(), g, {{"poses", poses}, {"sums", sums}}, "next");
  for (int s = 0; s < 3; ++s)
    for (int w = 0; w < kTrackPoseWords; ++w)
      EXPECT_EQ(got[s * kTrackPoseWords + w], poses[s * kTrackPoseWords + w])
          << "slot " << s << " word " << w;
  // By hand: x = -b / (2 (1 + damping)); t' = t + x[3..5].
  const double d = 2 * (1 + kernels::TrackStep{}.damping);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(got[3 * kTrackPoseWords + 9 + i], poses[3 * kTrackPoseWords + 9 + i] - b[3 + i] / d,
                1e-6);
  const Eigen::Vector3d omega(-b[0] / d, -b[1] / d, -b[2] / d);
  const Eigen::Matrix3d want = Eigen::AngleAxisd(omega.norm(), omega.normalized()) * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(got[3 * kTrackPoseWords + 3 * i + j], want(i, j), 1e-5);
}

// The chain the tracker records (normal equations, solve, ... ) from a pose 1 cm and 3 degrees
// off comes back to the rendered pose: an end-to-end check against the scene's truth.
TEST_F(DeviceTest, TrackIcpChainRecoversTheRenderedPose) {
  TrackBox box;
  box.rotation =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.5, 1, -0.2).normalized()).toRotationMatrix();
  box.translation = Eigen::Vector3d(-0.03, 0.02, 0.7);
  const int w = 640, h = 480;
  const TrackFrame f = render_track_frame(w, h, {box});
  const ModelRows model = make_model(box.half, 20);
  std::vector<float> poses(kTrackPoseWords, 0.0f);
  const Eigen::Matrix3d off =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, -1, 0.4).normalized()).toRotationMatrix();
  put_pose(poses, 0, off * box.rotation, box.translation + Eigen::Vector3d(0.006, -0.005, 0.006), 1,
           1);
  kernels::TrackAssociation a = association(w, h);
  a.gate = 0.03f;
  a.tukey_c = 0.02f;
  Graph g;
  const TensorId depth = g.input("depth", i32({kernels::packed_depth_words(h, w)}));
  const TensorId camera = g.input("camera", f32({kernels::kCameraWords}));
  const TensorId m = g.input("model", f32({3, model.stride, kTrackModelWords}));
  const TensorId counts = g.input("counts", i32({3}));
  TensorId pose = g.input("poses", f32({1, 16}));
  for (int it = 0; it < 10; ++it) {
    const TensorId sums = kernels::add_track_normal_equations(g, "ne" + std::to_string(it), depth,
                                                              camera, pose, m, counts, a);
    pose = kernels::add_track_solve(g, "solve" + std::to_string(it), pose, sums, {});
  }
  g.output("pose", pose);
  Plan plan(ctx(), g);
  plan.set_input("depth", kernels::pack_u16(f.depth));
  plan.set_input("camera", kernels::camera_tensor(f.k, f.depth_scale));
  plan.set_input("model", model.words);
  plan.set_input("counts", model.counts);
  plan.set_input("poses", poses);
  plan.run();
  const std::vector<float> got = plan.output("pose");
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r(i, j) = got[3 * i + j];
  const Eigen::Vector3d t(got[9], got[10], got[11]);
  EXPECT_LT((t - box.translation).norm(), 0.001);
  EXPECT_LT(Eigen::AngleAxisd(r * box.rotation.transpose()).angle(), 0.01);
}

}  // namespace
}  // namespace pvn3d::test
