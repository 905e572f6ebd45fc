// Back-projection with the pinhole intrinsics: for pixel (u = column, v = row) with depth z > 0,
// x = (u - cx) z / fx, y = (v - cy) z / fy (PVN3D's dpt_2_cld); zeros where z is 0.
// Output: the 3 x H x W point image (row 0 = x).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "camera.glsl"

layout(binding = 0) readonly buffer Depth { float depth[]; };    // [H, W] metres
layout(binding = 1) readonly buffer Camera { float camera[]; };  // [8]
layout(binding = 2) writeonly buffer Xyz { float xyz[]; };       // [3, H, W]

layout(push_constant) uniform Push {
  uint width;
  uint pixels;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.pixels) return;
  const float z = depth[i];
  precise float x = (float(i % p.width) - camera[kCamCx]) * z * camera[kCamInvFx];
  precise float y = (float(i / p.width) - camera[kCamCy]) * z * camera[kCamInvFy];
  const bool valid = z > 0.0;
  xyz[i] = valid ? x : 0.0;
  xyz[p.pixels + i] = valid ? y : 0.0;
  xyz[2 * p.pixels + i] = valid ? z : 0.0;
}
