// `pvn3d eval --model M`: PoseEstimator as a PosePredictor.
#include <cmath>
#include <stdexcept>

#include "host/estimator/device_handle.h"
#include "host/eval/pose_predictor.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d {

namespace {

// The evaluator hands depth in metres; the estimator takes raw 16-bit depth and its scale. At
// 10000 units per metre (YCB-Video's) the round trip costs at most 0.05 mm, far below any
// sensor's noise, and reaches 6.5 m.
constexpr float kUnitsPerMetre = 10000.0f;

class ModelPredictor final : public PosePredictor {
 public:
  explicit ModelPredictor(const PredictorOptions& o)
      : estimator_(o.context
                       ? PoseEstimator(o.model_path, options(o), device_from_context(o.context))
                       : PoseEstimator(o.model_path, options(o))),
        name_("pvn3d:" + o.model_path + (o.gt_masks ? " (ground-truth masks)" : "")),
        gt_masks_(o.gt_masks) {}

  std::string name() const override { return name_; }
  bool needs_images() const override { return true; }
  bool needs_gt_labels() const override { return gt_masks_; }

  std::vector<PosePrediction> predict(const FrameInput& f) override {
    depth_as_units(f, kUnitsPerMetre, depth_);
    const CameraIntrinsics k = intrinsics_of(f);
    Frame frame{{f.rgb.width, f.rgb.height, f.rgb.data},
                {f.depth_width, f.depth_height, depth_},
                k,
                kUnitsPerMetre};
    if (gt_masks_) frame.labels = {f.rgb.width, f.rgb.height, f.labels};
    const FrameResult r = estimator_.estimate(frame);
    std::vector<PosePrediction> out;
    for (const ObjectPose& o : r.objects) {
      PosePrediction p = prediction_of(o.class_id, o.rotation, o.translation, o.confidence);
      for (const auto& [name, value] : o.evidence.features)
        p.evidence[name] = value;
      p.evidence["expected_points"] = o.evidence.expected_points;
      p.evidence["points"] = o.points;
      p.evidence["fit_rmse"] = o.fit_rmse;
      out.push_back(p);
    }
    return out;
  }

 private:
  static EstimatorOptions options(const PredictorOptions& o) {
    EstimatorOptions e;
    e.multi_instance = o.multi_instance;
    e.device = o.device;
    e.precision = o.precision;
    e.min_confidence = o.min_confidence;
    e.min_instance_votes = o.min_instance_votes;
    e.max_instances_per_class = o.max_instances_per_class;
    e.labels_from_frame = o.gt_masks;
    e.icp = !o.icp_model_points.empty();
    e.icp_model_points = o.icp_model_points;
    return e;
  }

  PoseEstimator estimator_;
  std::string name_;
  bool gt_masks_;
  std::vector<uint16_t> depth_;
};

}  // namespace

std::unique_ptr<PosePredictor> make_model_predictor(const PredictorOptions& options) {
  return std::make_unique<ModelPredictor>(options);
}

}  // namespace pvn3d
