#include <stdexcept>

#include "host/eval/pose_predictor.h"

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
  for (const auto& g : it->second->gt)
    out.push_back({g.obj_id, g.R_m2c, g.t_m2c_mm / 1000.0, 1.0});  // BOP mm -> metres
  return out;
}

std::unique_ptr<PosePredictor> make_predictor(const PredictorOptions& options,
                                              const bop::Dataset& dataset) {
  if (options.kind == "gt") return std::make_unique<GtPredictor>(dataset);
  if (options.kind == "model") return make_model_predictor(options);
  throw std::runtime_error("unknown predictor '" + options.kind + "' (expected gt or model)");
}

}  // namespace pvn3d
