// How much a pose can be trusted: a confidence in [0, 1] that the pose is right (ADD-S < 2 cm),
// from the evidence the pipeline has for it:
//
//   votes            inliers / points: the share of the instance's points whose votes were used.
//   surface          visible-surface agreement: of the posed model's surface samples that face
//                    the camera and land on valid depth, the share within kSurfaceTolerance of the
//                    observed depth, against those in front of an observed surface that lies
//                    behind them (space the camera saw as empty). Samples behind the observed
//                    depth are occluded and count for neither.
//   visible_share    of those camera-facing samples, the share not occluded: a pose whose model
//                    hides behind what was observed (an object "seen" behind a wall) has none.
//   points_explained the share of the instance's own points (the ones segmentation gave it) within
//                    kPointTolerance of the posed model's surface: how well the posed model
//                    explains what was observed. A model too small or too large for the points, or
//                    points of a flat wall, leave many unexplained.
//   log_support      log(points / expected), expected being the number of sampled points the
//                    posed object's unoccluded visible surface should receive (its projected area
//                    in pixels x sampled points / valid depth pixels), clamped to [1/20, 20];
//                    its square as well, so that too many points count against a pose as too few.
//   fit_relative     the RMS residual of the keypoint fit / the object's diameter.
//   log_points       log(points).
//
// confidence = 1 / (1 + exp(-(w . features + b))), a logistic model whose weights
// (kConfidenceWeights) were fitted by tools/fit_confidence.py on synthetic frames that the
// measured held-out sets do not share (bench/RESULTS.md, "Poses an app can trust"). Objects
// without surface samples (model files written before they existed) have only votes and the fit:
// their confidence is votes x 1 / (1 + (fit_relative / 0.05)^2), not calibrated.
#pragma once

#include <array>
#include <span>

#include "host/model_file.h"
#include "host/pose/kabsch.h"

namespace pvn3d {

// The frame's depth at the model's size as the device's preprocessing resampled it (frames of
// any size and layout become this one), with the intrinsics of that size.
struct DepthFrame {
  int width = 0, height = 0;
  std::span<const float> metres;  // [height * width]; 0 (or not finite): no measurement
  float fx = 0, fy = 0, cx = 0, cy = 0;
};

struct PoseEvidence {
  int points = 0;          // points assigned to the instance
  int inliers = 0;         // of them, the ones whose votes were used
  double fit_rmse = 0;     // RMS residual of the keypoint fit, metres
  int sampled_points = 0;  // points sampled from the frame (the network's N)
  int valid_pixels = 0;    // pixels with a depth measurement
  // The instance's points, camera frame, x y z w rows (w unused).
  std::span<const float> points_xyzw{};
};

// The features, in the order of kConfidenceWeights.
enum ConfidenceFeature {
  kVotes,
  kSurface,
  kVisibleShare,
  kPointsExplained,
  kLogSupport,
  kLogSupportSquared,
  kFitRelative,
  kLogPoints,
  kConfidenceFeatureCount
};
extern const std::array<const char*, kConfidenceFeatureCount> kConfidenceFeatureNames;
extern const std::array<double, kConfidenceFeatureCount> kConfidenceWeights;
extern const double kConfidenceBias;

struct PoseConfidence {
  double confidence = 0;
  std::array<double, kConfidenceFeatureCount> features{};
  bool surface_checked = false;  // the object has surface samples (else only votes and fit)
  double expected_points = 0;    // sampled points the unoccluded visible surface should receive
  // Surface samples facing the camera that land on valid depth, by what the depth says of them.
  int surface_agreeing = 0, surface_contradicted = 0, surface_occluded = 0;
  int points_explained = 0, points_checked = 0;
};

constexpr double kSurfaceTolerance = 0.02;  // metres: the depth a right pose may be off by
constexpr double kPointTolerance = 0.015;   // metres: a point this near the surface is explained

// Throws std::invalid_argument when the depth frame is inconsistent.
PoseConfidence pose_confidence(const ObjectInfo& object, const pose::RigidTransform& pose,
                               const PoseEvidence& evidence, const DepthFrame& depth);

}  // namespace pvn3d
