#include "host/eval/tracking_predictor.h"

#include <chrono>
#include <cmath>

#include "host/tracker/model_points.h"

namespace pvn3d {

namespace {

// As the model predictor: 10000 raw units per metre (0.05 mm round trip, 6.5 m range).
constexpr float kUnitsPerMetre = 10000.0f;

EstimatorOptions estimator_options(const TrackingPredictorOptions& o) {
  EstimatorOptions e;
  e.multi_instance = o.multi_instance;
  // Every detected pose seeds the tracker, as `pvn3d eval` scores every pose by default: the
  // tracker judges each against the depth after its first ICP (TrackedObject::confidence), and
  // an object the detection's confidence dropped would stay untracked until the next detection.
  e.min_confidence = 0;
  return e;
}

}  // namespace

TrackingPredictor::TrackingPredictor(const TrackingPredictorOptions& o)
    : device_(o.device ? o.device : open_device()),
      estimator_(o.model_path, estimator_options(o), device_),
      name_("pvn3d-track:" + o.model_path),
      keep_better_(o.keep_better) {
  TrackerOptions t = o.tracker;
  t.width = 0;  // the model's size: the frames must suit the estimator anyway
  t.height = 0;
  tracker::load_model_points(o.models_dir, static_cast<int>(estimator_.model().classes.size()), t,
                             o.model_normals);
  tracker_ = std::make_unique<Tracker>(estimator_.model(), t, device_);
}

std::vector<PosePrediction> TrackingPredictor::predict(const FrameInput& f) {
  depth_as_units(f, kUnitsPerMetre, depth_);
  const CameraIntrinsics k = intrinsics_of(f);
  const DepthImage depth{f.depth_width, f.depth_height, depth_};
  ++stats_.frames;
  const bool new_scene = f.scene_id != scene_;
  const bool detect = new_scene || tracker_->needs_detection();
  if (detect) {
    scene_ = f.scene_id;
    const auto t0 = std::chrono::steady_clock::now();
    // A new scene starts from the detection alone; within a scene it replaces what is tracked or
    // (keep_better) challenges it.
    tracker_->seed(
        estimator_.estimate({f.rgb.width, f.rgb.height, f.rgb.data}, depth, k, kUnitsPerMetre),
        new_scene || !keep_better_ ? SeedMode::kReplace : SeedMode::kKeepBetter);
    stats_.detection_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ++stats_.detections;
  }
  const TrackResult r = tracker_->track(depth, k, kUnitsPerMetre);
  stats_.track_ms.push_back(r.times.total_ms);
  std::vector<PosePrediction> out;
  for (const TrackedObject& o : r.objects) {
    if (o.lost) ++stats_.losses;
    // A lost object's pose is its last tracked one: stale, so not predicted; unless it is this
    // frame's detection, which the depth did not confirm (scored by that low confidence).
    if (o.lost && !(detect && o.frames_tracked == 0)) continue;
    out.push_back(prediction_of(o.class_id, o.rotation, o.translation, o.confidence));
  }
  return out;
}

}  // namespace pvn3d
