// Inverse-distance interpolation from the three nearest known points (PointNet++
// `three_interpolate`): out[c, i] = sum_t weight[i, t] * features[c, idx[i, t]], t = 0, 1, 2 in
// that order. features is C x m, idx and weight are n x 3 (three_nn's outputs), out is C x n and
// may be a slice of a concatenation (FP's [interpolated, skip]).
//
// One invocation per point, looping over the channels: its three indices and weights are read
// once, and consecutive invocations write consecutive outputs of each channel.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Features;  // C x m, r32f (r16f in the fp16 variant)
layout(binding = 1) readonly buffer Idx { int idx[]; };
layout(binding = 2) readonly buffer Weight { float weight[]; };
layout(binding = 3) writeonly buffer Out { feature_t o[]; };

layout(push_constant) uniform Push {
  uint channels;
  uint m;
  uint n;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  const int i0 = idx[3 * i], i1 = idx[3 * i + 1], i2 = idx[3 * i + 2];
  const float w0 = weight[3 * i], w1 = weight[3 * i + 1], w2 = weight[3 * i + 2];
  for (uint c = 0; c < p.channels; ++c) {
    const int row = int(c * p.m);
    o[c * p.n + i] = STORE(w0 * texelFetch(Features, row + i0).r + w1 * texelFetch(Features, row + i1).r +
                           w2 * texelFetch(Features, row + i2).r);
  }
}
