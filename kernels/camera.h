// The camera tensor the preprocessing shaders read: [8] f32 = fx, fy, cx, cy, 1/fx, 1/fy,
// depth scale (raw units per metre), 1/depth scale. It is a graph input, so the intrinsics may
// change from frame to frame without re-recording. The reciprocals are computed here, once, so
// that the shaders and the CPU references multiply by the same numbers.
#pragma once

#include <array>
#include <string>

namespace pvn3d::kernels {

struct Intrinsics {
  float fx = 0, fy = 0, cx = 0, cy = 0;
};

constexpr int kCameraWords = 8;

// Throws std::invalid_argument naming the value: fx, fy and the depth scale must be finite and
// positive, cx and cy finite.
void validate_camera(const Intrinsics& k, float depth_scale);
std::array<float, kCameraWords> camera_tensor(const Intrinsics& k, float depth_scale);

}  // namespace pvn3d::kernels
