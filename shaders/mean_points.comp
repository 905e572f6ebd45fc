// Mean over the points of every channel: out[c] = (1 / N) sum_n x[c, n], x = C x N (DenseFusion's
// AvgPool1d over all N points). One workgroup per channel: each invocation sums a strided share,
// then a tree in shared memory adds the LOCAL partial sums in a fixed order, so the result does
// not depend on timing.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint LOCAL = 1;  // == local_size_x, a power of two

layout(binding = 0) readonly buffer X { feature_t x[]; };     // C x N
layout(binding = 1) writeonly buffer Out { feature_t o[]; };  // C

layout(push_constant) uniform Push {
  uint channels;
  uint n;
} p;

shared float s_sum[LOCAL];

void main() {
  const uint c = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  const uint t = gl_LocalInvocationID.x;
  // c is the same for the whole workgroup, so every invocation reaches the barriers or none does.
  if (c >= p.channels) return;
  const uint base = c * p.n;
  float sum = 0.0;
  for (uint i = t; i < p.n; i += LOCAL) sum += float(x[base + i]);
  s_sum[t] = sum;
  barrier();
  for (uint s = LOCAL / 2; s > 0; s >>= 1) {
    if (t < s) s_sum[t] += s_sum[t + s];
    barrier();
  }
  if (t == 0) o[c] = STORE(s_sum[0] / float(p.n));
}
