// out[c, n] = x[c, idx[n]] (kernels/gather_points.h): the RGB features at the sampled pixels.
// Indices outside [0, P) give 0. One invocation per output element on a 2-D grid (x: the point,
// y: the channel; no integer division per element), so neighbouring lanes share the index loads'
// cache lines.
#version 450

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer X { float x[]; };    // C x P
layout(binding = 1) readonly buffer Idx { int idx[]; };  // N
layout(binding = 2) writeonly buffer Y { float y[]; };   // C x N

layout(push_constant) uniform Push {
  int P;
  int N;
} p;

void main() {
  const int n = int(gl_GlobalInvocationID.x);
  const int c = int(gl_GlobalInvocationID.y);
  if (n >= p.N) return;
  const int k = idx[n];
  y[c * p.N + n] = k >= 0 && k < p.P ? x[c * p.P + k] : 0.0;
}
