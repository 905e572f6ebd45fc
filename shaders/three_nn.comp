// The three nearest known points of every unknown point, and their interpolation weights
// (PointNet++ `three_nn` plus the weights PointnetFPModule computes from it):
//   d2_i: squared distance, (ux-x)^2 + (uy-y)^2 + (uz-z)^2 in that order, never fused;
//   insertion with strict `<`, so equal distances keep the lower index first;
//   slots with no point (fewer than 3 known points) keep index 0 and d2 = +inf (the official
//   kernel's double 1e40 stored as float);
//   w_i = (1 / (sqrt(d2_i) + 1e-8)) / sum_i (1 / (sqrt(d2_i) + 1e-8)); an empty slot weighs 0.
// One invocation per unknown point; idx, dist2 and weight are n x 3.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Unknown;  // 3 x n, r32f
layout(binding = 1) uniform textureBuffer Known;    // 3 x m, r32f
layout(binding = 2) writeonly buffer Idx { int idx[]; };
layout(binding = 3) writeonly buffer Dist2 { float dist2[]; };
layout(binding = 4) writeonly buffer Weight { float weight[]; };

layout(push_constant) uniform Push {
  uint n;
  uint m;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  const float ux = texelFetch(Unknown, int(i)).r;
  const float uy = texelFetch(Unknown, int(p.n + i)).r;
  const float uz = texelFetch(Unknown, int(2 * p.n + i)).r;
  const float inf = uintBitsToFloat(0x7f800000u);
  float b1 = inf, b2 = inf, b3 = inf;
  int i1 = 0, i2 = 0, i3 = 0;
  const int m = int(p.m);
  for (int k = 0; k < m; ++k) {
    const float x = texelFetch(Known, k).r;
    const float y = texelFetch(Known, m + k).r;
    const float z = texelFetch(Known, 2 * m + k).r;
    precise const float d = (ux - x) * (ux - x) + (uy - y) * (uy - y) + (uz - z) * (uz - z);
    if (d < b1) {
      b3 = b2; i3 = i2;
      b2 = b1; i2 = i1;
      b1 = d; i1 = k;
    } else if (d < b2) {
      b3 = b2; i3 = i2;
      b2 = d; i2 = k;
    } else if (d < b3) {
      b3 = d; i3 = k;
    }
  }
  // 1 / (inf + 1e-8) is 0: an empty slot weighs nothing.
  const float r1 = 1.0 / (sqrt(b1) + 1e-8);
  const float r2 = 1.0 / (sqrt(b2) + 1e-8);
  const float r3 = 1.0 / (sqrt(b3) + 1e-8);
  const float norm = r1 + r2 + r3;
  idx[3 * i] = i1;
  idx[3 * i + 1] = i2;
  idx[3 * i + 2] = i3;
  dist2[3 * i] = b1;
  dist2[3 * i + 1] = b2;
  dist2[3 * i + 2] = b3;
  weight[3 * i] = r1 / norm;
  weight[3 * i + 1] = r2 / norm;
  weight[3 * i + 2] = r3 / norm;
}
