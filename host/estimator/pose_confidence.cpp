#include "host/estimator/pose_confidence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pvn3d {

const std::array<const char*, kConfidenceFeatureCount> kConfidenceFeatureNames = {
    "votes",         "surface",
    "visible_share", "points_explained",
    "log_support",   "log_support_squared",
    "fit_relative",  "log_points"};

// Fitted by tools/fit_confidence.py (its output pasted here; bench/RESULTS.md has the command).
const std::array<double, kConfidenceFeatureCount> kConfidenceWeights = {
    22.8990, 0.9502, 3.6242, 7.6703, 2.6585, -2.5797, -1.3195, 0.0394};
const double kConfidenceBias = -30.2772;

namespace {

// Support ratios beyond this (either way) say no more than it.
constexpr double kMaxSupportRatio = 20;

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

void check_depth(const DepthFrame& d) {
  if (d.width <= 0 || d.height <= 0 ||
      d.metres.size() != static_cast<size_t>(d.width) * static_cast<size_t>(d.height))
    throw std::invalid_argument("pose confidence: the depth frame holds " +
                                std::to_string(d.metres.size()) + " pixels for " +
                                std::to_string(d.width) + " x " + std::to_string(d.height));
  if (!(d.fx > 0) || !(d.fy > 0))
    throw std::invalid_argument("pose confidence: the focal lengths must be positive");
}

// Projects the posed surface samples and compares them with the observed depth (the surface and
// support terms' evidence).
void check_surface(const ObjectInfo& object, const pose::RigidTransform& pose, const DepthFrame& d,
                   PoseConfidence& c) {
  const double sample_area =
      object.surface_area / static_cast<double>(object.surface_points.size());
  double visible_pixels = 0;  // projected area of the unoccluded camera-facing surface
  for (size_t i = 0; i < object.surface_points.size(); ++i) {
    const Eigen::Vector3d p = pose.apply(vec(object.surface_points[i]));
    const Eigen::Vector3d n = pose.rotation * vec(object.surface_normals[i]);
    if (!(p.z() > 0)) continue;
    const double facing = -n.dot(p.normalized());  // cos of the angle to the viewing ray
    if (facing <= 0) continue;
    const double u = d.fx * p.x() / p.z() + d.cx, v = d.fy * p.y() / p.z() + d.cy;
    const long iu = std::lround(u), iv = std::lround(v);
    if (iu < 0 || iv < 0 || iu >= d.width || iv >= d.height) continue;
    const double observed =
        d.metres[static_cast<size_t>(iv) * static_cast<size_t>(d.width) + static_cast<size_t>(iu)];
    if (!(observed > 0) || !std::isfinite(observed)) continue;
    if (observed < p.z() - kSurfaceTolerance) {
      ++c.surface_occluded;
      continue;
    }
    if (observed > p.z() + kSurfaceTolerance)
      ++c.surface_contradicted;
    else
      ++c.surface_agreeing;
    visible_pixels += sample_area * facing * d.fx * d.fy / (p.z() * p.z());
  }
  c.expected_points = visible_pixels;
}

// The share of the instance's points within kPointTolerance of the posed surface: each point,
// taken into the object frame, against its nearest surface sample's tangent plane (the samples
// are about a centimetre apart, too coarse for the point-to-point distance alone); a point farther
// than kPointTolerance plus the sample spacing from every sample is not explained however its
// plane lies.
void check_points(const ObjectInfo& object, const pose::RigidTransform& pose,
                  std::span<const float> xyzw, PoseConfidence& c) {
  const double spacing =
      std::sqrt(object.surface_area / static_cast<double>(object.surface_points.size()));
  const double reach2 = (kPointTolerance + spacing) * (kPointTolerance + spacing);
  const Eigen::Matrix3d rt = pose.rotation.transpose();
  for (size_t i = 0; i + 4 <= xyzw.size(); i += 4) {
    const Eigen::Vector3d q =
        rt * (Eigen::Vector3d(xyzw[i], xyzw[i + 1], xyzw[i + 2]) - pose.translation);
    double best = std::numeric_limits<double>::infinity();
    size_t nearest = 0;
    for (size_t k = 0; k < object.surface_points.size(); ++k) {
      const double d2 = (q - vec(object.surface_points[k])).squaredNorm();
      if (d2 < best) best = d2, nearest = k;
    }
    ++c.points_checked;
    if (best > reach2) continue;
    const double plane =
        std::abs(vec(object.surface_normals[nearest]).dot(q - vec(object.surface_points[nearest])));
    if (plane <= kPointTolerance) ++c.points_explained;
  }
}

}  // namespace

PoseConfidence pose_confidence(const ObjectInfo& object, const pose::RigidTransform& pose,
                               const PoseEvidence& e, const DepthFrame& depth) {
  check_depth(depth);
  PoseConfidence c;
  if (e.points <= 0) return c;
  auto& f = c.features;
  f[kVotes] = std::clamp(static_cast<double>(e.inliers) / e.points, 0.0, 1.0);
  const bool fit_known = std::isfinite(e.fit_rmse) && e.fit_rmse >= 0 && object.diameter > 0;
  f[kFitRelative] = fit_known ? e.fit_rmse / object.diameter : 1.0;
  f[kLogPoints] = std::log(static_cast<double>(e.points));
  if (object.surface_points.empty() || !(object.surface_area > 0)) {
    const double r = f[kFitRelative] / 0.05;
    c.confidence = fit_known ? f[kVotes] / (1.0 + r * r) : 0.0;
    return c;
  }
  c.surface_checked = true;
  check_surface(object, pose, depth, c);
  // visible pixels -> sampled points: the sampler draws sampled_points of valid_pixels.
  const double share = e.valid_pixels > 0
                           ? std::min(1.0, static_cast<double>(e.sampled_points) / e.valid_pixels)
                           : 0.0;
  c.expected_points *= share;
  check_points(object, pose, e.points_xyzw, c);
  const int seen = c.surface_agreeing + c.surface_contradicted;
  f[kSurface] = seen > 0 ? static_cast<double>(c.surface_agreeing) / seen : 0.0;
  f[kVisibleShare] = seen > 0 ? static_cast<double>(seen) / (seen + c.surface_occluded) : 0.0;
  f[kPointsExplained] =
      c.points_checked > 0 ? static_cast<double>(c.points_explained) / c.points_checked : 0.0;
  const double ratio = c.expected_points > 0 ? e.points / c.expected_points : kMaxSupportRatio;
  f[kLogSupport] = std::log(std::clamp(ratio, 1.0 / kMaxSupportRatio, kMaxSupportRatio));
  f[kLogSupportSquared] = f[kLogSupport] * f[kLogSupport];
  double z = kConfidenceBias;
  for (int i = 0; i < kConfidenceFeatureCount; ++i)
    z += kConfidenceWeights[static_cast<size_t>(i)] * f[static_cast<size_t>(i)];
  c.confidence = 1.0 / (1.0 + std::exp(-z));
  if (!fit_known) c.confidence = 0;
  return c;
}

}  // namespace pvn3d
