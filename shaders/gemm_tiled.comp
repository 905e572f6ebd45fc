// Y = act(W X + b), the same contract as gemm_texel.comp (X: K x N, Wt: K x Mpad packed, bias:
// Mpad, Y: M x N), for GPUs: a workgroup of 16 x 8 invocations computes a 64 x 64 tile of Y,
// staging 16-deep slices of both operands in shared memory; each invocation accumulates 8 x 4
// outputs in registers. 128 invocations and 8 KiB of shared memory fit every Vulkan device.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x = 16, local_size_y = 8) in;
layout(constant_id = 0) const bool RELU = false;

layout(binding = 0) readonly buffer X { feature_t x[]; };
layout(binding = 1) readonly buffer Wt { feature_t wt[]; };
layout(binding = 2) readonly buffer Bias { feature_t bias[]; };
layout(binding = 3) writeonly buffer Y { feature_t y[]; };

layout(push_constant) uniform Push {
  uint M;
  uint N;
  uint K;
  uint Mpad;
} p;

const uint BM = 64;
const uint BN = 64;
const uint BK = 16;
const uint THREADS = 128;

shared vec4 w_tile[BK][BM / 4];
shared vec4 x_tile[BK][BN / 4];

void main() {
  const uint tx = gl_LocalInvocationID.x;  // 0..15: 4 columns each
  const uint ty = gl_LocalInvocationID.y;  // 0..7: 8 rows each
  const uint tid = ty * 16 + tx;
  const uint m_base = gl_WorkGroupID.y * BM;
  const uint n_base = gl_WorkGroupID.x * BN;

  vec4 acc[8];
  for (uint i = 0; i < 8; ++i) {
    const uint m = m_base + ty * 8 + i;
    acc[i] = vec4(m < p.Mpad ? float(bias[m]) : 0.0);
  }

  for (uint k0 = 0; k0 < p.K; k0 += BK) {
    // Each invocation stages two vec4 of each operand: BK x 64 floats = 256 vec4 per tile.
    for (uint r = 0; r < 2; ++r) {
      const uint e = tid + r * THREADS;  // vec4 index in the tile
      const uint kk = e / (BM / 4);
      const uint c4 = (e % (BM / 4)) * 4;
      const uint k = k0 + kk;
      vec4 wv = vec4(0.0);
      vec4 xv = vec4(0.0);
      if (k < p.K) {
        const uint m = m_base + c4;
        if (m < p.Mpad) {  // Mpad is a multiple of 8, so m..m+3 are all in range
          const uint wbase = k * p.Mpad + m;
          wv = vec4(float(wt[wbase]), float(wt[wbase + 1]), float(wt[wbase + 2]), float(wt[wbase + 3]));
        }
        const uint n = n_base + c4;
        const uint xbase = k * p.N + n;
        if (n + 3 < p.N) {
          xv = vec4(float(x[xbase]), float(x[xbase + 1]), float(x[xbase + 2]), float(x[xbase + 3]));
        } else {
          if (n + 0 < p.N) xv.x = float(x[xbase]);
          if (n + 1 < p.N) xv.y = float(x[xbase + 1]);
          if (n + 2 < p.N) xv.z = float(x[xbase + 2]);
        }
      }
      w_tile[kk][c4 / 4] = wv;
      x_tile[kk][c4 / 4] = xv;
    }
    barrier();
    for (uint kk = 0; kk < BK; ++kk) {
      const vec4 xv = x_tile[kk][tx];
      const vec4 wa = w_tile[kk][ty * 2];
      const vec4 wb = w_tile[kk][ty * 2 + 1];
      acc[0] += wa.x * xv;
      acc[1] += wa.y * xv;
      acc[2] += wa.z * xv;
      acc[3] += wa.w * xv;
      acc[4] += wb.x * xv;
      acc[5] += wb.y * xv;
      acc[6] += wb.z * xv;
      acc[7] += wb.w * xv;
    }
    barrier();
  }

  const uint n = n_base + tx * 4;
  for (uint i = 0; i < 8; ++i) {
    const uint m = m_base + ty * 8 + i;
    if (m >= p.M) break;
    vec4 v = acc[i];
    if (RELU) v = max(v, vec4(0.0));
    const uint row = m * p.N;
    if (n + 0 < p.N) y[row + n + 0] = STORE(v.x);
    if (n + 1 < p.N) y[row + n + 1] = STORE(v.y);
    if (n + 2 < p.N) y[row + n + 2] = STORE(v.z);
    if (n + 3 < p.N) y[row + n + 3] = STORE(v.w);
  }
}
