// `pvn3d track`: the tracker (include/pvn3d/tracker.h) behind the predictor interface, so that
// `pvn3d eval`'s evaluation scores it. Frames come in dataset order (scene by scene, ascending
// image ids); each scene starts with a detection by the PVN3D estimator, and a new detection runs
// at the start of any frame after the tracker asked for one (a loss, nothing tracked, or every
// `redetect_every` frames). The tracker then refines the poses on the frame itself, so a
// detection frame reports detection + ICP. With keep_better, a detection within a scene
// challenges the tracked poses and the one the depth supports better is kept
// (SeedMode::kKeepBetter). An object lost in a frame is not predicted in it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "host/eval/pose_predictor.h"
#include "pvn3d/pose_estimator.h"
#include "pvn3d/tracker.h"

namespace pvn3d {

struct TrackingStats {
  int frames = 0, detections = 0, losses = 0;
  std::vector<double> track_ms;      // track() of every frame
  std::vector<double> detection_ms;  // estimate() of every detection
};

struct TrackingPredictorOptions {
  std::string model_path;
  // The device both the estimator and the tracker use; empty: open one ($PVN3D_DEVICE).
  Device device;
  bool multi_instance = false;
  // The tracker's model points: the dataset's meshes (host/tracker/model_points.h).
  std::string models_dir;
  bool model_normals = false;  // load the meshes' normals too (back faces skipped)
  TrackerOptions tracker;      // model points, width, height and device are set here
  // Within a scene, detections challenge the tracked poses (SeedMode::kKeepBetter) instead of
  // replacing them (measured slightly worse on the generated sequences: bench/RESULTS.md).
  bool keep_better = false;
};

class TrackingPredictor final : public PosePredictor {
 public:
  explicit TrackingPredictor(const TrackingPredictorOptions& options);
  std::string name() const override { return name_; }
  bool needs_images() const override { return true; }
  std::vector<PosePrediction> predict(const FrameInput& frame) override;
  const TrackingStats& stats() const { return stats_; }

 private:
  Device device_;
  PoseEstimator estimator_;
  std::unique_ptr<Tracker> tracker_;
  std::string name_;
  bool keep_better_ = false;
  int scene_ = -1;
  std::vector<uint16_t> depth_;
  TrackingStats stats_;
};

}  // namespace pvn3d
