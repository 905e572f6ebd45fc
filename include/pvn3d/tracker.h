// pvn3d-vk's tracker: a pose for every camera frame between detections, for AR.
//
//   pvn3d::PoseEstimator estimator("ycb.pvn3d");
//   pvn3d::TrackerOptions o;
//   o.model_points = ...;  // per class, surface points (and normals) in the object frame
//   pvn3d::Tracker tracker(estimator.model(), o);
//   for (each frame) {
//     if (tracker.needs_detection()) tracker.seed(estimator.estimate(rgb, depth, k, scale));
//     pvn3d::TrackResult r = tracker.track(depth, k, scale);
//     for (const pvn3d::TrackedObject& t : r.objects) if (!t.lost) use(t.rotation, t.translation);
//   }
//
// A detection (a PoseEstimator's FrameResult) seeds the tracked objects. Seed with every detected
// pose (EstimatorOptions::min_confidence = 0): the tracker's first ICP and its own confidence
// judge each one against the depth, and a pose the estimator's threshold dropped is not tracked
// until the next detection (on the generated sequences of bench/RESULTS.md, ADD-S AUC 62.6
// seeding every pose against 36.8 at the estimator's default threshold). Then per frame, on the
// device, each object's last pose is refined against the new depth image by point-to-plane ICP
// with projective data association: the object's model points are put into the camera frame by
// the pose and projected to their pixels, whose depth is back-projected and whose normal comes
// from the depth image; a few iterations of Tukey-weighted 6x6 normal equations, reduced and
// solved on the device (kernels/track_icp.h). The whole frame (every iteration of every object)
// is one command buffer recorded once, at construction, and submitted once per frame; the host
// uploads the depth and the poses and reads back the new poses and the counts behind the
// confidence. Shaders docs: kernels/track_icp.h.
//
// Per object the result says how well the depth supports the pose (confidence: the fraction of
// the object's camera-facing model points in the image that lie on the measured surface, within
// `gate`) and whether the track was lost: the confidence fell below `min_confidence`, the object
// left the view (too few of its camera-facing points inside the image), there was no depth where
// it should be, or the refined pose was not finite. A lost object is reported once, with its last
// good pose and `lost = true` (never as a fresh pose), and is no longer tracked. The tracker asks
// for a new detection (needs_detection) when an object was lost, when nothing is tracked, or every
// `redetect_every` frames to pick up new objects.
//
// Threads: a tracker is not thread-safe; it may share its device with estimators (open_device).
//
// Errors: the constructor throws std::invalid_argument for inconsistent options (naming the
// option) and pvn3d::Error when no Vulkan device is usable. seed() throws std::invalid_argument
// for a detection that cannot come from this model (a class id or name the model does not have),
// a non-finite or non-rigid pose, more objects than max_objects, or an object of a class without
// model points. track() throws std::invalid_argument for a depth image of another size than the
// tracker's, and for implausible intrinsics or depth scale. All-invalid depth is not an error:
// every object is reported lost (kNoDepth).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d {

struct TrackerOptions {
  // The frame size; 0 x 0: the model's input size.
  int width = 0, height = 0;
  // Per class id (index 0, the background, is ignored): the object's surface points in the object
  // frame, metres (for example a BOP mesh's vertices, evenly sampled; at most 60000 per class), and
  // optionally their outward normals (empty, or one per point). With normals the points facing
  // away from the camera are skipped; without them a fully visible object's confidence is about
  // half as high, so lower min_confidence.
  std::vector<std::vector<std::array<float, 3>>> model_points;
  std::vector<std::vector<std::array<float, 3>>> model_normals;
  // The most objects tracked at once (the device work is recorded for this many).
  int max_objects = 8;
  // ICP iterations per frame; the gate shrinks geometrically from initial_gate to gate (metres),
  // and Tukey's constant is the gate, so the first iterations catch larger motions and the last
  // ones ignore what is not on the object.
  int iterations = 6;
  float initial_gate = 0.04f;
  float gate = 0.015f;
  // Neighbouring depth pixels differing by more than this (metres) lie across an edge: no normal
  // is taken across it.
  float depth_edge = 0.02f;
  // Fit along the model points' normals (rotated by the pose) where model_normals has them,
  // instead of along the normals of the depth image, which then only tell where the surface is
  // measured. On the generated 160 x 120 sequences of bench/RESULTS.md it scored slightly lower.
  bool fit_model_normals = false;
  // Loss tests (see above).
  float min_confidence = 0.3f;
  // Partly outside the image an object can slide along its visible faces (the image border is no
  // edge of the object): measured on a box leaving the image, 1.3 cm of drift at 55 % in view.
  float min_view_fraction = 0.5f;
  // Ask for a detection every this many tracked frames after a seed (0: only when needed).
  int redetect_every = 0;
  // Device index or name substring when the tracker opens its own device; validation layer on.
  std::string device;
  bool validation = false;
};

enum class TrackLoss {
  kNone,
  kLowConfidence,  // too little of the object lies on the measured surface
  kLeftView,       // too little of it is inside the image (or it is behind the camera)
  kNoDepth,        // no depth where the object should be (an all-invalid frame included)
  kInvalidPose,    // the refined pose is not finite
};
PVN3D_API const char* track_loss_name(TrackLoss loss);

struct TrackedObject {
  int class_id = 0;
  std::string class_name;
  int instance = 0;
  // Object -> camera. This frame's refined pose, or when lost the last pose tracked.
  std::array<std::array<double, 3>, 3> rotation{};
  std::array<double, 3> translation{};
  bool lost = false;
  TrackLoss loss = TrackLoss::kNone;
  double confidence = 0;     // inliers / in_view, in [0, 1]
  double view_fraction = 0;  // in_view / camera-facing model points
  double rms_residual = 0;   // point-to-plane RMS over the inliers, metres
  int inliers = 0, in_view = 0;
  int frames_tracked = 0;  // frames tracked since its detection, this one included
};

struct TrackTimes {
  double upload_ms = 0;  // depth and poses into host-visible memory
  double device_ms = 0;  // submit to completion: every ICP iteration of every object
  double total_ms = 0;   // all of track()
};

struct TrackResult {
  std::vector<TrackedObject> objects;  // the objects tracked this frame and those lost in it
  bool needs_detection = false;
  std::string detection_reason;  // why, when needs_detection
  int frames_since_detection = 0;
  TrackTimes times;
};

// How seed() treats what is tracked already.
enum class SeedMode {
  // The detection replaces every tracked object (a new scene, or the app's own choice).
  kReplace,
  // Beyond the paper: each detected object of a class that is tracked already challenges the
  // nearest tracked object of its class. The next track() refines both poses and keeps the one
  // the depth supports better (the higher confidence; a lost pose never wins), so a periodic
  // redetection cannot replace a good track by a worse detection, and a detection corrects a
  // track that drifted. Tracked objects the detection missed stay tracked; detected objects of
  // classes not tracked are added. Challengers beyond max_objects slots are dropped.
  kKeepBetter,
};

class PVN3D_API Tracker {
 public:
  // `model`: the estimator's model() (class names, input size). `device`: share an estimator's
  // device (open_device, PoseEstimator::device()); an empty Device opens one from
  // options.device.
  Tracker(const ModelSummary& model, const TrackerOptions& options, const Device& device = {});
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  // Takes the detection's objects (an unusable detection has none) as `mode` says.
  void seed(const FrameResult& detection, SeedMode mode = SeedMode::kReplace);
  // `depth_scale`: raw depth units per metre, as PoseEstimator::estimate.
  TrackResult track(const DepthImage& depth, const CameraIntrinsics& k, float depth_scale);

  // Before the first seed, after a loss, with nothing tracked, or redetect_every frames after a
  // seed; the last track()'s needs_detection until the next seed.
  bool needs_detection() const;
  int tracked_objects() const;
  std::string device_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pvn3d
