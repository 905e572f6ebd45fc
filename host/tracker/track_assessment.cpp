#include "host/tracker/track_assessment.h"

#include <cmath>
#include <stdexcept>

#include "kernels/track_icp.h"

namespace pvn3d::tracker {

TrackAssessment assess_track(std::span<const float> sums, bool pose_finite, double min_confidence,
                             double min_view_fraction) {
  if (sums.size() != static_cast<size_t>(kernels::kTrackSumWords))
    throw std::invalid_argument("assess_track: a sums row has " +
                                std::to_string(kernels::kTrackSumWords) + " words, got " +
                                std::to_string(sums.size()));
  TrackAssessment a;
  const double front = sums[kernels::kTrackFront];
  const double in_view = sums[kernels::kTrackInView];
  const double measured = sums[kernels::kTrackMeasured];
  const double inliers = sums[kernels::kTrackInliers];
  a.inliers = static_cast<int>(inliers);
  a.in_view = static_cast<int>(in_view);
  a.view_fraction = front > 0 ? in_view / front : 0.0;
  a.confidence = in_view > 0 ? inliers / in_view : 0.0;
  a.rms_residual = inliers > 0 ? std::sqrt(sums[kernels::kTrackResidual2] / inliers) : 0.0;
  if (!pose_finite)
    a.loss = TrackLoss::kInvalidPose;
  else if (front <= 0 || a.view_fraction < min_view_fraction)
    a.loss = TrackLoss::kLeftView;
  else if (measured <= 0)
    a.loss = TrackLoss::kNoDepth;
  else if (a.confidence < min_confidence)
    a.loss = TrackLoss::kLowConfidence;
  return a;
}

}  // namespace pvn3d::tracker
