#include "host/eval/pose_confidence.h"

#include <algorithm>
#include <cmath>

namespace pvn3d {

namespace {
constexpr double kHalfSupportPoints = 20;
constexpr double kHalfFitResidual = 0.1;  // fit RMS / keypoint spread
}  // namespace

double pose_confidence(const PoseEvidence& e) {
  if (e.points <= 0) return 0;
  const double agreement = std::clamp(static_cast<double>(e.inliers) / e.points, 0.0, 1.0);
  const double support = e.points / (e.points + kHalfSupportPoints);
  double fit = 0;
  if (e.keypoint_spread > 0 && std::isfinite(e.fit_rmse) && e.fit_rmse >= 0) {
    const double r = e.fit_rmse / e.keypoint_spread / kHalfFitResidual;
    fit = 1.0 / (1.0 + r * r);
  }
  return agreement * support * fit;
}

double keypoint_spread(const std::vector<std::array<double, 3>>& keypoints,
                       const std::array<double, 3>& center) {
  if (keypoints.empty()) return 0;
  double sum = 0;
  for (const auto& k : keypoints)
    for (int i = 0; i < 3; ++i)
      sum += (k[i] - center[i]) * (k[i] - center[i]);
  return std::sqrt(sum / static_cast<double>(keypoints.size()));
}

}  // namespace pvn3d
