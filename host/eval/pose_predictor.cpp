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

}  // namespace pvn3d
