// The public API end to end on the committed 64 x 48 frame (tests/data/frame_tiny, made by
// `pvn3d synth --frames 1 --seed 3 --width 64 --height 48`) with a tiny random-weight model: the
// poses mean nothing, the pipeline is real. What is checked: the frame's valid-point count against
// the depth image itself, determinism over repeated frames, and the errors a caller sees.
#include "pvn3d/pose_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/support/device_test.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

class Estimator : public DeviceTest {
 protected:
  PoseEstimator make(EstimatorOptions options = keep_all_poses()) {
    return make_tiny_estimator(options);
  }
};

TEST_F(Estimator, RunsTheWholePipelineOnACommittedFrame) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make();
  EXPECT_EQ(est.model().config, "tiny");
  EXPECT_EQ(est.model().width, 64);
  EXPECT_EQ(est.model().classes.size(), 6u);
  const FrameResult r = est.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
  int valid = 0;
  for (uint16_t d : f.depth.data)
    valid += d > 0;
  EXPECT_EQ(r.valid_points, valid);
  EXPECT_TRUE(r.usable) << r.reason;
  for (const ObjectPose& o : r.objects) {
    EXPECT_GE(o.class_id, 1);
    EXPECT_LT(o.class_id, 6);
    EXPECT_EQ(o.class_name, est.model().classes[o.class_id]);
    EXPECT_EQ(o.keypoints.size(), 8u);
    // A rotation, whatever the weights: orthonormal with determinant +1.
    double det = 0;
    const auto& R = o.rotation;
    det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
          R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
          R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
    EXPECT_NEAR(det, 1.0, 1e-6);
    EXPECT_GE(o.score, 0.0);
    EXPECT_LE(o.score, 1.0);
    EXPECT_GE(o.confidence, 0.0);
    EXPECT_LE(o.confidence, 1.0);
  }
  EXPECT_GT(r.times.device_ms, 0.0);
}

TEST_F(Estimator, PosesBelowTheConfidenceThresholdAreCountedNotReported) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator all = make();
  const FrameResult a = all.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
  ASSERT_FALSE(a.objects.empty());
  EXPECT_EQ(a.low_confidence, 0);
  // Half way between the lowest and the highest confidence found: those below go.
  double lo = 1, hi = 0;
  for (const ObjectPose& o : a.objects) {
    lo = std::min(lo, o.confidence);
    hi = std::max(hi, o.confidence);
  }
  EstimatorOptions options = keep_all_poses();
  options.min_confidence = (lo + hi) / 2;
  PoseEstimator some = make(options);
  const FrameResult b = some.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
  size_t above = 0;
  for (const ObjectPose& o : a.objects)
    above += o.confidence >= options.min_confidence;
  EXPECT_EQ(b.objects.size(), above);
  EXPECT_EQ(static_cast<size_t>(b.low_confidence), a.objects.size() - above);
  for (const ObjectPose& o : b.objects)
    EXPECT_GE(o.confidence, options.min_confidence);
  options.min_confidence = 1.5;
  EXPECT_THROW(make(options), std::invalid_argument);
}

TEST_F(Estimator, RepeatedFramesGiveIdenticalPoses) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make();
  const FrameResult a = est.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
  for (int i = 0; i < 3; ++i) {
    const FrameResult b = est.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (size_t o = 0; o < a.objects.size(); ++o) {
      EXPECT_EQ(a.objects[o].rotation, b.objects[o].rotation);
      EXPECT_EQ(a.objects[o].translation, b.objects[o].translation);
    }
  }
}

TEST_F(Estimator, AFrameWithoutDepthIsNotUsableAndSaysWhy) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make();
  const std::vector<uint16_t> zeros(f.depth.data.size(), 0);
  const FrameResult r =
      est.estimate(f.rgb_view(), {f.depth.width, f.depth.height, zeros}, f.k(), f.scale());
  EXPECT_FALSE(r.usable);
  EXPECT_EQ(r.valid_points, 0);
  EXPECT_TRUE(r.objects.empty());
  EXPECT_NE(r.reason.find("400"), std::string::npos) << r.reason;
}

TEST_F(Estimator, BadFramesAreRefusedWithTheReason) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make();
  auto message = [&](const ColorImage& rgb, const DepthImage& depth, CameraIntrinsics k, float s) {
    try {
      est.estimate(rgb, depth, k, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::vector<uint8_t> small_rgb(32 * 24 * 3);
  EXPECT_NE(message({32, 24, small_rgb}, f.depth_view(), f.k(), f.scale())
                .find("the colour image is 32 x 24 but the depth image 64 x 48"),
            std::string::npos);
  EXPECT_NE(message({64, 48, small_rgb}, f.depth_view(), f.k(), f.scale()).find("holds"),
            std::string::npos);
  CameraIntrinsics bad = f.k();
  bad.fx = -1;
  EXPECT_NE(message(f.rgb_view(), f.depth_view(), bad, f.scale()).find("fx"), std::string::npos);
  EXPECT_NE(message(f.rgb_view(), f.depth_view(), f.k(), 0.0f).find("scale"), std::string::npos);
}

TEST_F(Estimator, MorePointsThanValidPixelsAreWrapPadded) {
  // 4096 points from a 64 x 48 frame with 2831 valid pixels: every valid pixel is taken once and
  // the sample is wrap-padded to N as the official code does (docs/pvn3d-notes.md 3.5).
  const TinyFrame f = TinyFrame::load();
  EstimatorOptions o = keep_all_poses();
  o.num_points = 4096;
  PoseEstimator est = make(o);
  EXPECT_EQ(est.model().num_points, 4096);
  const FrameResult r = est.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale());
  EXPECT_TRUE(r.usable) << r.reason;
  EXPECT_EQ(r.valid_points, 2831);
}

TEST_F(Estimator, FewerPointsThanTheFirstCentresAreRefused) {
  EstimatorOptions o = keep_all_poses();
  o.num_points = 100;  // the tiny network's SA1 picks 128 centres
  try {
    make(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than the network's first 128 centres"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(Estimator, AMissingModelIsAModelError) {
  EXPECT_THROW(PoseEstimator("/nonexistent/model.pvn3d", {}, shared_device()), ModelError);
}

}  // namespace
}  // namespace pvn3d::test
