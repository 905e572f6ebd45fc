// EstimatorOptions::warm_up: the frame run at construction so that the first estimate() compiles
// nothing. That it makes the first frame fast is a timing, measured by `pvn3d-bench --first-pose`
// (bench/RESULTS.md), not tested here. What is tested: the option is honoured (startup() counts
// the frame run, none without it), and a warmed estimator gives exactly the results of an
// unwarmed one on the same frames (the committed 64 x 48 frame, a frame without depth, a frame
// twice the model's size, a frame in the second slot, with ICP), so the warm-up leaves nothing
// behind that a frame reads; the frame timeout does not bound it, a small frame limit shrinks it.
#include <gtest/gtest.h>

#include "pvn3d/pose_estimator.h"
#include "tests/support/device_test.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

class EstimatorWarmUp : public DeviceTest {};

// Every field of the results, bit for bit (expect_same_poses and the rest).
void expect_same_results(const FrameResult& got, const FrameResult& want) {
  expect_same_poses(got, want);
  EXPECT_EQ(got.reason, want.reason);
  ASSERT_EQ(got.objects.size(), want.objects.size());
  for (size_t o = 0; o < got.objects.size(); ++o) {
    const ObjectPose &g = got.objects[o], &w = want.objects[o];
    EXPECT_EQ(g.instance, w.instance);
    EXPECT_EQ(g.points, w.points);
    EXPECT_EQ(g.score, w.score);
    EXPECT_EQ(g.center, w.center);
    EXPECT_EQ(g.keypoints, w.keypoints);
    EXPECT_EQ(g.fit_rmse, w.fit_rmse);
  }
}

EstimatorOptions without_warm_up(EstimatorOptions o = keep_all_poses()) {
  o.warm_up = false;
  return o;
}

// The committed frame with every pixel repeated 2 x 2, and intrinsics that make the model-size
// image it is resampled to the original (tests/runtime/estimator_frames_test.cpp has the
// arithmetic): a frame whose layout is not the warm-up's.
struct DoubledFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::vector<uint16_t> depth;
  CameraIntrinsics k;

  explicit DoubledFrame(const TinyFrame& f) : width(2 * f.rgb.width), height(2 * f.rgb.height) {
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const size_t from = static_cast<size_t>((y / 2) * f.rgb.width + x / 2);
        for (int c = 0; c < 3; ++c)
          rgb.push_back(f.rgb.data[3 * from + c]);
        depth.push_back(f.depth.data[from]);
      }
    const CameraIntrinsics m = f.k();
    k = {2 * m.fx, 2 * m.fy, 2 * (m.cx + 0.5f) - 0.5f, 2 * (m.cy + 0.5f) - 0.5f};
  }
  Frame frame(float scale) const {
    return {{width, height, rgb}, {width, height, depth}, k, scale};
  }
};

TEST_F(EstimatorWarmUp, IsOnByDefaultAndRunsOneFrameAtConstruction) {
  EXPECT_TRUE(EstimatorOptions{}.warm_up);
  const PoseEstimator est = make_tiny_estimator();
  EXPECT_EQ(est.startup().warm_up_frames, 1);
  EXPECT_GT(est.startup().warm_up_ms, 0.0);
}

TEST_F(EstimatorWarmUp, OffRunsNothingAtConstruction) {
  const PoseEstimator est = make_tiny_estimator(without_warm_up());
  EXPECT_EQ(est.startup().warm_up_frames, 0);
  EXPECT_EQ(est.startup().warm_up_ms, 0.0);
}

TEST_F(EstimatorWarmUp, LeavesEveryResultAsWithoutIt) {
  const TinyFrame f = TinyFrame::load();
  const DoubledFrame doubled(f);
  const std::vector<uint16_t> no_depth(f.depth.data.size(), 0);
  const Frame empty{f.rgb_view(), {f.depth.width, f.depth.height, no_depth}, f.k(), f.scale()};
  PoseEstimator warm = make_tiny_estimator();
  PoseEstimator cold = make_tiny_estimator(without_warm_up());
  ASSERT_EQ(warm.startup().warm_up_frames, 1);
  const FrameResult first = warm.estimate(f.frame());
  EXPECT_TRUE(first.usable) << first.reason;
  EXPECT_FALSE(first.objects.empty());
  expect_same_results(first, cold.estimate(f.frame()));
  expect_same_results(warm.estimate(empty), cold.estimate(empty));
  expect_same_results(warm.estimate(doubled.frame(f.scale())),
                      cold.estimate(doubled.frame(f.scale())));
  // Two in flight: the second goes to slot 1, which the warm-up never ran.
  const Ticket wa = warm.submit(f.frame()), wb = warm.submit(doubled.frame(f.scale()));
  const Ticket ca = cold.submit(f.frame()), cb = cold.submit(doubled.frame(f.scale()));
  expect_same_results(warm.wait(wb), cold.wait(cb));
  expect_same_results(warm.wait(wa), cold.wait(ca));
}

TEST_F(EstimatorWarmUp, LeavesIcpRefinedPosesAsWithoutIt) {
  const TinyFrame f = TinyFrame::load();
  EstimatorOptions o = keep_all_poses();
  o.icp = true;
  // Model points for ICP: each object's keypoints and box corners (few, but a real refinement).
  const PoseEstimator probe = make_tiny_estimator(without_warm_up());
  o.icp_model_points.resize(probe.model().classes.size());
  for (size_t c = 1; c < o.icp_model_points.size(); ++c) {
    const ObjectSummary& obj = probe.model().objects[c - 1];
    o.icp_model_points[c] = obj.keypoints;
    o.icp_model_points[c].insert(o.icp_model_points[c].end(), obj.corners.begin(),
                                 obj.corners.end());
  }
  PoseEstimator warm = make_tiny_estimator(o);
  PoseEstimator cold = make_tiny_estimator(without_warm_up(o));
  EXPECT_EQ(warm.startup().warm_up_frames, 1);
  const FrameResult r = warm.estimate(f.frame());
  ASSERT_FALSE(r.objects.empty());
  EXPECT_GT(r.times.icp_ms, 0.0);  // ICP ran on the frame
  expect_same_results(r, cold.estimate(f.frame()));
}

// device_timeout_ms bounds frames; the warm-up, which compiles, waits at least the default.
TEST_F(EstimatorWarmUp, IsNotBoundByTheFrameTimeout) {
  EstimatorOptions o = keep_all_poses();
  o.device_timeout_ms = 0;  // no frame could finish in time
  EXPECT_EQ(make_tiny_estimator(o).startup().warm_up_frames, 1);
}

// A frame limit below the model's size: the warm-up frame shrinks to fit it.
TEST_F(EstimatorWarmUp, FitsAFrameLimitBelowTheModelsSize) {
  const TinyFrame f = TinyFrame::load();
  EstimatorOptions o = keep_all_poses();
  o.max_frame_pixels = 100;
  PoseEstimator warm = make_tiny_estimator(o);
  PoseEstimator cold = make_tiny_estimator(without_warm_up(o));
  EXPECT_EQ(warm.startup().warm_up_frames, 1);
  // The committed frame's top-left 10 x 10 pixels.
  std::vector<uint8_t> rgb;
  std::vector<uint16_t> depth;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) {
      const size_t from = static_cast<size_t>(y * f.rgb.width + x);
      rgb.insert(rgb.end(), &f.rgb.data[3 * from], &f.rgb.data[3 * from + 3]);
      depth.push_back(f.depth.data[from]);
    }
  const Frame small{{10, 10, rgb}, {10, 10, depth}, {10, 10, 4.5f, 4.5f}, f.scale()};
  expect_same_results(warm.estimate(small), cold.estimate(small));
  // The smallest limit there is: a 1 x 1 warm-up frame.
  o.max_frame_pixels = 1;
  EXPECT_EQ(make_tiny_estimator(o).startup().warm_up_frames, 1);
}

}  // namespace
}  // namespace pvn3d::test
