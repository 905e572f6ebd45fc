// out[c, n] = x[c, idx[n]] (kernels/gather_points.h): the RGB features at the sampled pixels.
// Indices outside [0, P) give 0. One invocation per output element, n fastest, so neighbouring
// lanes share the index loads' cache lines.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float x[]; };    // C x P
layout(binding = 1) readonly buffer Idx { int idx[]; };  // N
layout(binding = 2) writeonly buffer Y { float y[]; };   // C x N

layout(push_constant) uniform Push {
  int count;  // C * N
  int P;
  int N;
} p;

void main() {
  const int i = int(flat_index());
  if (i >= p.count) return;
  const int n = i % p.N;
  const int c = i / p.N;
  const int k = idx[n];
  y[i] = k >= 0 && k < p.P ? x[c * p.P + k] : 0.0;
}
