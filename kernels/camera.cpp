#include "kernels/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pvn3d::kernels {

namespace {
void require(bool ok, const char* what, float value, const char* rule) {
  if (ok) return;
  std::ostringstream s;
  s << "camera: " << what << " must be " << rule << ", got " << value;
  throw std::invalid_argument(s.str());
}
}  // namespace

void validate_camera(const Intrinsics& k, float depth_scale) {
  require(std::isfinite(k.fx) && k.fx > 0, "fx", k.fx, "finite and > 0");
  require(std::isfinite(k.fy) && k.fy > 0, "fy", k.fy, "finite and > 0");
  require(std::isfinite(k.cx), "cx", k.cx, "finite");
  require(std::isfinite(k.cy), "cy", k.cy, "finite");
  require(std::isfinite(depth_scale) && depth_scale > 0, "the depth scale", depth_scale,
          "finite and > 0 (raw depth units per metre)");
}

std::array<float, kCameraWords> camera_tensor(const Intrinsics& k, float depth_scale) {
  validate_camera(k, depth_scale);
  return {k.fx, k.fy, k.cx, k.cy, 1.0f / k.fx, 1.0f / k.fy, depth_scale, 1.0f / depth_scale};
}

}  // namespace pvn3d::kernels
