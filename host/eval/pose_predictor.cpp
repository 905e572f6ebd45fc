#include <cmath>

#include "host/eval/pose_predictor.h"

namespace pvn3d {

void depth_as_units(const FrameInput& f, float units_per_metre, std::vector<uint16_t>& out) {
  out.resize(f.depth_m.size());
  for (size_t i = 0; i < f.depth_m.size(); ++i) {
    const float units = std::round(f.depth_m[i] * units_per_metre);
    out[i] = units > 0 && units < 65536.0f ? static_cast<uint16_t>(units) : 0;
  }
}

CameraIntrinsics intrinsics_of(const FrameInput& f) {
  return {static_cast<float>(f.K(0, 0)), static_cast<float>(f.K(1, 1)),
          static_cast<float>(f.K(0, 2)), static_cast<float>(f.K(1, 2))};
}

PosePrediction prediction_of(int obj_id, const std::array<std::array<double, 3>, 3>& rotation,
                             const std::array<double, 3>& translation, double score) {
  PosePrediction p;
  p.obj_id = obj_id;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      p.R(i, j) = rotation[i][j];
    p.t(i) = translation[i];
  }
  p.score = score;
  return p;
}

}  // namespace pvn3d
