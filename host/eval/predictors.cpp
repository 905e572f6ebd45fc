#include <stdexcept>

#include "host/eval/pose_predictor.h"
#include "runtime/error.h"

namespace pvn3d {

GtPredictor::GtPredictor(const bop::Dataset& dataset) {
  for (const auto& scene : dataset.scenes())
    for (const auto& f : scene.frames)
      frames_[{f.scene_id, f.im_id}] = &f;
}

std::vector<PosePrediction> GtPredictor::predict(const FrameInput& frame) {
  std::vector<PosePrediction> out;
  auto it = frames_.find({frame.scene_id, frame.im_id});
  if (it == frames_.end()) return out;
  const bop::Frame& f = *it->second;
  for (size_t g = 0; g < f.gt.size(); ++g) {
    const double score = f.gt_info.size() == f.gt.size() ? f.gt_info[g].visib_fract : 1.0;
    out.push_back({f.gt[g].obj_id, f.gt[g].R_m2c, f.gt[g].t_m2c_mm / 1000.0, score});  // mm -> m
  }
  return out;
}

std::unique_ptr<PosePredictor> make_predictor(const PredictorOptions& options,
                                              const bop::Dataset& dataset) {
  if (options.kind == "gt") return std::make_unique<GtPredictor>(dataset);
  if (options.kind == "model") return make_model_predictor(options);
  if (options.kind == "csv") return make_csv_predictor(options.csv_path, dataset);
  throw Error("unknown predictor '" + options.kind + "' (expected gt, model or csv)");
}

}  // namespace pvn3d
