// Raw depth to metres: z = raw * (1 / depth scale) where raw > 1e-6 (PVN3D's valid mask), else 0.
// The raw depth is u16 (two to a word, little-endian, as a PNG decodes) or f32.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "camera.glsl"
layout(constant_id = 1) const bool U16 = true;

layout(binding = 0) readonly buffer Raw { uint raw[]; };        // [ceil(P / 2)] or [P]
layout(binding = 1) readonly buffer Camera { float camera[]; };  // [8]
layout(binding = 2) writeonly buffer Depth { float depth[]; };   // [P] metres

layout(push_constant) uniform Push {
  uint pixels;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.pixels) return;
  const float d = U16 ? float((raw[i >> 1] >> (16 * (i & 1))) & 0xFFFFu) : uintBitsToFloat(raw[i]);
  precise float z = d * camera[kCamInvDepthScale];
  // No measurement: zero, negative, NaN (fails the comparison) or infinite (float input).
  depth[i] = d > 1e-6 && !isinf(d) ? z : 0.0;
}
