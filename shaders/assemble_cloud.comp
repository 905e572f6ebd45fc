// The point-branch input, 9 x N: xyz (metres) and colour (0-255, the model's channel order) of
// the N sampled pixels `choose`, and their normals (PVN3D's cld_rgb_nrm, channel-major).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Xyz { float xyz[]; };          // [3, P]
layout(binding = 1) readonly buffer Rgb { float rgb[]; };          // [3, P]
layout(binding = 2) readonly buffer Normals { float normals[]; };  // [3, N]
layout(binding = 3) readonly buffer Choose { int choose[]; };      // [N]
layout(binding = 4) writeonly buffer Cloud { float cloud[]; };     // [9, N]

layout(push_constant) uniform Push {
  uint pixels;
  uint n;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  const uint q = uint(choose[i]);
  for (uint c = 0; c < 3; ++c) {
    cloud[c * p.n + i] = xyz[c * p.pixels + q];
    cloud[(3 + c) * p.n + i] = rgb[c * p.pixels + q];
    cloud[(6 + c) * p.n + i] = normals[c * p.n + i];
  }
}
