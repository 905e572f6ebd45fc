// out[c, n] = x[c, idx[n]] (kernels/gather_points.h): the RGB features at the sampled pixels.
// Indices outside [0, P) give 0. One invocation per output element on a 2-D grid (x: the point,
// y: the channel; no integer division per element), so neighbouring lanes share the index loads'
// cache lines.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer X { feature_t x[]; };    // C x P
layout(binding = 1) readonly buffer Idx { int idx[]; };  // N
layout(binding = 2) writeonly buffer Y { feature_t y[]; };   // C x N

layout(push_constant) uniform Push {
  int P;
  int N;
} p;

void main() {
  const int n = int(gl_GlobalInvocationID.x);
  const int c = int(gl_GlobalInvocationID.y);
  if (n >= p.N) return;
  const int k = idx[n];
  y[c * p.N + n] = STORE(k >= 0 && k < p.P ? float(x[c * p.P + k]) : 0.0);
}
