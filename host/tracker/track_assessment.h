// The tracker's per-object verdict from the counts of its last normal-equations pass
// (kernels/track_icp.h): how well the depth supports the pose, and whether the track is lost.
#pragma once

#include <span>

#include "pvn3d/tracker.h"

namespace pvn3d::tracker {

struct TrackAssessment {
  TrackLoss loss = TrackLoss::kNone;
  double confidence = 0;     // inliers / in view
  double view_fraction = 0;  // in view / facing the camera
  double rms_residual = 0;   // metres, over the inliers
  int inliers = 0, in_view = 0;
};

// `sums`: one object's row of track_normal_equations' output (kTrackSumWords); `pose_finite`:
// whether the refined pose is. The first failing test names the loss: a non-finite pose, then
// too little in view (nothing facing the camera counts as nothing in view), then no depth at any
// of the points in view, then too low a confidence.
TrackAssessment assess_track(std::span<const float> sums, bool pose_finite, double min_confidence,
                             double min_view_fraction);

}  // namespace pvn3d::tracker
