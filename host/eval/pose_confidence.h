// The `score` that `pvn3d eval` puts in the BOP results CSV for a PVN3D pose. BOP ranks the
// estimates of an image by it (only the best-scored inst_count per object count in BOP19, and the
// BOP24 detection metrics integrate precision over it), so it must order good poses before bad
// ones; the inlier ratio alone was exactly 1 for most rows.
//
// Until a calibrated pose confidence exists, this combines the three pieces of evidence the
// pipeline has for a pose, each in (0, 1]:
//   agreement  inliers / points: the share of the instance's points whose centre votes agree;
//   support    points / (points + 20): how much of the point cloud segmentation gave the
//              instance (a pose from a handful of points is weak evidence);
//   fit        1 / (1 + (r / 0.1)^2) with r = fit RMS / keypoint spread: how well a rigid model
//              explains the voted keypoints (r is 0 for a perfect fit; 0.1 halves the score).
// confidence = agreement x support x fit. Replace pose_confidence to change the score; nothing
// else depends on its form.
#pragma once

#include <array>
#include <vector>

namespace pvn3d {

struct PoseEvidence {
  int points = 0;              // points assigned to the instance
  int inliers = 0;             // of them, the ones whose centre votes agree
  double fit_rmse = 0;         // RMS residual of the keypoint fit, metres
  double keypoint_spread = 0;  // RMS distance of the voted keypoints from the voted centre, metres
};

// In [0, 1]; 0 without points.
double pose_confidence(const PoseEvidence& evidence);

// RMS distance of `keypoints` from `center` (metres in, metres out; 0 without keypoints).
double keypoint_spread(const std::vector<std::array<double, 3>>& keypoints,
                       const std::array<double, 3>& center);

}  // namespace pvn3d
