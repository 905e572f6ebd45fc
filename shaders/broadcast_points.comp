// out[c, n] = x[c, 0] when x is C x 1 (DenseFusion's global feature repeated over the points), or
// x[c, n] when x is C x N (a copy into a slice of a concatenation that its producer could not
// write itself, e.g. a graph input). One invocation per output.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool BROADCAST = true;  // x is C x 1
#include "common.glsl"

layout(binding = 0) readonly buffer X { feature_t x[]; };
layout(binding = 1) writeonly buffer Out { feature_t o[]; };  // C x N

layout(push_constant) uniform Push {
  uint count;  // C x N
  uint n;
} p;

void main() {
  const uint e = flat_index();
  if (e >= p.count) return;
  // A copy: the index is chosen, not the value (a select of two float16_t values would need
  // fp16 arithmetic, which fp16 plans do not require).
  o[e] = x[BROADCAST ? e / p.n : e];
}
