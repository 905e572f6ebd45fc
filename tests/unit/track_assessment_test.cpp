// The tracker's verdict from a row of counts (host/tracker/track_assessment.h), by hand: the
// ratios, the RMS, and which loss the first failing test names.
#include "host/tracker/track_assessment.h"

#include <gtest/gtest.h>

#include <vector>

#include "kernels/track_icp.h"

namespace pvn3d::tracker {
namespace {

std::vector<float> row(float front, float in_view, float measured, float inliers, float r2) {
  std::vector<float> s(kernels::kTrackSumWords, 0.0f);
  s[kernels::kTrackFront] = front;
  s[kernels::kTrackInView] = in_view;
  s[kernels::kTrackMeasured] = measured;
  s[kernels::kTrackInliers] = inliers;
  s[kernels::kTrackResidual2] = r2;
  return s;
}

TEST(TrackAssessment, RatiosAndResidualByHand) {
  const TrackAssessment a = assess_track(row(200, 160, 150, 120, 120 * 4e-6f), true, 0.3, 0.5);
  EXPECT_EQ(a.loss, TrackLoss::kNone);
  EXPECT_DOUBLE_EQ(a.view_fraction, 0.8);
  EXPECT_DOUBLE_EQ(a.confidence, 0.75);
  EXPECT_NEAR(a.rms_residual, 0.002, 1e-9);
  EXPECT_EQ(a.inliers, 120);
  EXPECT_EQ(a.in_view, 160);
}

TEST(TrackAssessment, TheFirstFailingTestNamesTheLoss) {
  EXPECT_EQ(assess_track(row(200, 160, 150, 120, 0), false, 0.3, 0.5).loss,
            TrackLoss::kInvalidPose);
  EXPECT_EQ(assess_track(row(200, 90, 0, 0, 0), true, 0.3, 0.5).loss, TrackLoss::kLeftView);
  EXPECT_EQ(assess_track(row(0, 0, 0, 0, 0), true, 0.3, 0.5).loss, TrackLoss::kLeftView);
  EXPECT_EQ(assess_track(row(200, 160, 0, 0, 0), true, 0.3, 0.5).loss, TrackLoss::kNoDepth);
  EXPECT_EQ(assess_track(row(200, 160, 150, 47, 0), true, 0.3, 0.5).loss,
            TrackLoss::kLowConfidence);
  EXPECT_EQ(assess_track(row(200, 160, 150, 48, 0), true, 0.3, 0.5).loss, TrackLoss::kNone);
}

TEST(TrackAssessment, RefusesARowOfAnotherSize) {
  EXPECT_THROW(assess_track(std::vector<float>(5), true, 0.3, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d::tracker
