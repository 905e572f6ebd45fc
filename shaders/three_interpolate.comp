// Inverse-distance interpolation from the three nearest known points (PointNet++
// `three_interpolate`): out[c, i] = sum_t weight[i, t] * features[c, idx[i, t]], t = 0, 1, 2 in
// that order. features is C x m, idx and weight are n x 3 (three_nn's outputs), out is C x n and
// may be a slice of a concatenation (FP's [interpolated, skip]). One invocation per output.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Features;  // C x m, r32f
layout(binding = 1) readonly buffer Idx { int idx[]; };
layout(binding = 2) readonly buffer Weight { float weight[]; };
layout(binding = 3) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push {
  uint channels;
  uint m;
  uint n;
} p;

void main() {
  const uint e = flat_index();
  if (e >= p.channels * p.n) return;
  const uint c = e / p.n;
  const uint i = e - c * p.n;
  const int row = int(c * p.m);
  o[e] = weight[3 * i] * texelFetch(Features, row + idx[3 * i]).r +
         weight[3 * i + 1] * texelFetch(Features, row + idx[3 * i + 1]).r +
         weight[3 * i + 2] * texelFetch(Features, row + idx[3 * i + 2]).r;
}
