// Y = act(W X + b) for the shared MLPs and 1x1 convolutions: X is K x N, Y is M x N, W is packed
// on the host as Wt (K x Mpad, Mpad = M rounded up to 8, zero padded) so that eight consecutive
// output channels of one k are two texels.
//
// The variant for CPU Vulkan (lavapipe): each invocation owns a block of Y in registers (8 x 8 by
// default, 8 x 4, 4 x 8 or 4 x 4 by ROWS8 / COLS8) and reads both operands through uniform texel
// buffers. On lavapipe storage-buffer loads are the bottleneck and texel fetches are about 4x
// cheaper; shared memory and barriers do not pay, FMAs per fetch do (see bench/RESULTS.md): 8 x 8
// has 4 fetches feed 64 FMAs per k. But lavapipe runs 8 invocations as one 256-bit SIMD group, so
// each accumulator scalar is a vector register: 64 of them, more than AVX2's 16 or AVX-512's 32
// registers hold. The smaller blocks trade fetches per FMA for fewer spills; which wins depends on
// the machine, and is measured (kernels/gemm.h).
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const bool RELU = false;
// X read as rgba32f (N % 4 == 0) or as r32f.
layout(constant_id = 3) const bool X_VEC4 = true;
layout(constant_id = 4) const bool ROWS8 = true;  // 8 rows of Y per invocation, else 4
layout(constant_id = 5) const bool COLS8 = true;  // 8 columns of Y per invocation, else 4
const uint BLOCK_M = ROWS8 ? 8u : 4u;
const uint BLOCK_N = COLS8 ? 8u : 4u;

layout(binding = 0) uniform textureBuffer X;   // K x N
layout(binding = 1) uniform textureBuffer Wt;  // K x Mpad, rgba32f (rgba16f in the fp16 variant)
layout(binding = 2) readonly buffer Bias { feature_t bias[]; };  // Mpad
layout(binding = 3) writeonly buffer Y { feature_t y[]; };       // M x N

layout(push_constant) uniform Push {
  uint M;
  uint N;
  uint K;
  uint Mpad;
} p;

// One k of the block: rows 0-3 take w0, rows 4-7 w1 (ROWS8), columns 0-3 x0, 4-7 x1 (COLS8). The
// spec constants fold away the half a smaller block does not have.
void fma_block(inout vec4 acc[8][2], vec4 w0, vec4 w1, vec4 x0, vec4 x1) {
  acc[0][0] += w0.x * x0; acc[1][0] += w0.y * x0; acc[2][0] += w0.z * x0; acc[3][0] += w0.w * x0;
  if (COLS8) {
    acc[0][1] += w0.x * x1; acc[1][1] += w0.y * x1; acc[2][1] += w0.z * x1; acc[3][1] += w0.w * x1;
  }
  if (ROWS8) {
    acc[4][0] += w1.x * x0; acc[5][0] += w1.y * x0; acc[6][0] += w1.z * x0; acc[7][0] += w1.w * x0;
    if (COLS8) {
      acc[4][1] += w1.x * x1; acc[5][1] += w1.y * x1; acc[6][1] += w1.z * x1; acc[7][1] += w1.w * x1;
    }
  }
}

void main() {
  const uint n0 = gl_GlobalInvocationID.x * BLOCK_N;
  const uint m0 = gl_GlobalInvocationID.y * BLOCK_M;
  if (n0 >= p.N || m0 >= p.M) return;

  vec4 acc[8][2];
  for (uint i = 0; i < 8; ++i) {
    const float b = i < BLOCK_M ? float(bias[m0 + i]) : 0.0;
    acc[i][0] = vec4(b);
    acc[i][1] = vec4(b);
  }

  const int w_row = int(p.Mpad / 4);
  int wi = int(m0 / 4);
  if (X_VEC4) {
    // Past the end of a row the second texel belongs to the next row (harmless: those columns are
    // not stored) or, on the last row, to nothing: clamp so every fetch stays inside the buffer.
    const int x_row = int(p.N / 4);
    const int x_last = x_row * int(p.K) - 1;
    int xi = int(n0 / 4);
    for (uint k = 0; k < p.K; ++k) {
      const vec4 x0 = texelFetch(X, xi);
      const vec4 x1 = COLS8 ? texelFetch(X, min(xi + 1, x_last)) : vec4(0.0);
      const vec4 w0 = texelFetch(Wt, wi);
      const vec4 w1 = ROWS8 ? texelFetch(Wt, wi + 1) : vec4(0.0);
      fma_block(acc, w0, w1, x0, x1);
      xi += x_row;
      wi += w_row;
    }
  } else {
    const int x_last = int(p.N * p.K) - 1;
    int xi = int(n0);
    for (uint k = 0; k < p.K; ++k) {
      const vec4 x0 = vec4(texelFetch(X, xi).r, texelFetch(X, min(xi + 1, x_last)).r,
                           texelFetch(X, min(xi + 2, x_last)).r, texelFetch(X, min(xi + 3, x_last)).r);
      const vec4 x1 =
          COLS8 ? vec4(texelFetch(X, min(xi + 4, x_last)).r, texelFetch(X, min(xi + 5, x_last)).r,
                       texelFetch(X, min(xi + 6, x_last)).r, texelFetch(X, min(xi + 7, x_last)).r)
                : vec4(0.0);
      const vec4 w0 = texelFetch(Wt, wi);
      const vec4 w1 = ROWS8 ? texelFetch(Wt, wi + 1) : vec4(0.0);
      fma_block(acc, w0, w1, x0, x1);
      xi += int(p.N);
      wi += w_row;
    }
  }

  for (uint i = 0; i < BLOCK_M; ++i) {
    const uint m = m0 + i;
    if (m >= p.M) break;
    for (uint h = 0; h < BLOCK_N / 4; ++h) {
      vec4 v = acc[i][h];
      if (RELU) v = max(v, vec4(0.0));
      const uint n = n0 + 4 * h;
      const uint row = m * p.N;
      if (n + 0 < p.N) y[row + n + 0] = STORE(v.x);
      if (n + 1 < p.N) y[row + n + 1] = STORE(v.y);
      if (n + 2 < p.N) y[row + n + 2] = STORE(v.z);
      if (n + 3 < p.N) y[row + n + 3] = STORE(v.w);
    }
  }
}
