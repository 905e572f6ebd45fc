// What `pvn3d eval` asks of a pose estimator: one frame in, a list of object poses out. The
// PVN3D estimator implements it (host/eval/model_predictor.cpp, made from `--model`); GtPredictor
// returns the ground truth so the whole evaluation path can be checked end to end (its AUC must be
// 100).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "host/eval/bop_dataset.h"
#include "host/io/image_io.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d {

class Context;

struct FrameInput {
  int scene_id = 0, im_id = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // pixels, OpenCV pinhole
  Image8 rgb;  // H x W x 3, RGB order; empty unless needs_images()
  int depth_width = 0, depth_height = 0;
  std::vector<float> depth_m;  // H x W metres, 0 = no measurement; empty unless needs_images()
  // H x W class ids from the ground-truth masks (host/eval/gt_labels.h); empty unless
  // needs_gt_labels().
  std::vector<uint16_t> labels;
};

// The frame's depth in raw units of 1 / units_per_metre metres, as a PoseEstimator takes it (0
// where there is no measurement or the value does not fit 16 bits), into `out`.
void depth_as_units(const FrameInput& f, float units_per_metre, std::vector<uint16_t>& out);
// The frame's pinhole intrinsics as the public API names them.
CameraIntrinsics intrinsics_of(const FrameInput& f);

struct PosePrediction {
  int obj_id = 0;  // BOP object id (the dataset's models_info.json key)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // object -> camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // metres
  double score = 1.0;
  // The evidence behind the score where the predictor has it (name -> value: the terms and
  // counts of ObjectPose::Evidence), else empty.
  std::map<std::string, double> evidence{};
};

// A pose the public API reports (ObjectPose, TrackedObject: row-major rotation, metres) as the
// evaluator's prediction of `obj_id`, scored by `score`.
PosePrediction prediction_of(int obj_id, const std::array<std::array<double, 3>, 3>& rotation,
                             const std::array<double, 3>& translation, double score);

class PosePredictor {
 public:
  virtual ~PosePredictor() = default;
  virtual std::string name() const = 0;
  // Whether predict() reads rgb and depth; the evaluator skips loading them otherwise.
  virtual bool needs_images() const = 0;
  virtual std::vector<PosePrediction> predict(const FrameInput& frame) = 0;
  // Whether predict() reads FrameInput::labels (the ground-truth masks, --gt-masks).
  virtual bool needs_gt_labels() const { return false; }
  // The time the predictor took for a frame when it knows it better than the wall clock around
  // predict() (a results file's time column; negative: unknown). nullopt: measure.
  virtual std::optional<double> frame_seconds(int /*scene_id*/, int /*im_id*/) const {
    return std::nullopt;
  }
};

// The ground-truth poses of the dataset's frames, scored by their visib_fract (1 without
// scene_gt_info.json), so the BOP19 rule of scoring only the best-scored estimates per object
// keeps the most visible ones, which are the ones it scores against.
class GtPredictor final : public PosePredictor {
 public:
  explicit GtPredictor(const bop::Dataset& dataset);
  std::string name() const override { return "gt"; }
  bool needs_images() const override { return false; }
  std::vector<PosePrediction> predict(const FrameInput& frame) override;

 private:
  std::map<std::pair<int, int>, const bop::Frame*> frames_;  // (scene, image) -> frame
};

struct PredictorOptions {
  std::string kind;        // "gt", "model" or "csv"
  std::string model_path;  // for "model"
  std::string csv_path;    // for "csv": a BOP19 results file
  bool multi_instance = false;
  // For "model": poses below this confidence are not reported (EstimatorOptions::min_confidence;
  // 0 keeps all, so that the confidence report sees every pose).
  double min_confidence = 0;
  int min_instance_votes = 0;  // EstimatorOptions's: 0 scales with the points sampled
  int max_instances_per_class = 4;
  // For "model": vote within the ground-truth masks instead of the predicted segmentation
  // (EstimatorOptions::labels_from_frame).
  bool gt_masks = false;
  std::string device;                      // for "model": the Vulkan device selector
  Precision precision = Precision::kAuto;  // for "model": EstimatorOptions::precision
  // For "model": run on this device instead of opening one (tests share theirs); `device` is
  // then ignored.
  std::shared_ptr<Context> context;
  // For "model": ICP models per class (index 0 empty); non-empty enables ICP refinement.
  std::vector<std::vector<std::array<float, 3>>> icp_model_points;
};

// Throws pvn3d::Error for an unknown kind; "model" loads the model and opens the device
// (PoseEstimator's errors). The model's class c is the dataset's object id c.
std::unique_ptr<PosePredictor> make_predictor(const PredictorOptions& options,
                                              const bop::Dataset& dataset);
// The poses of a BOP19 results CSV (host/eval/csv_predictor.h).
std::unique_ptr<PosePredictor> make_csv_predictor(const std::string& csv_path,
                                                  const bop::Dataset& dataset);
// The PVN3D estimator (PoseEstimator) behind the predictor interface.
std::unique_ptr<PosePredictor> make_model_predictor(const PredictorOptions& options);

}  // namespace pvn3d
