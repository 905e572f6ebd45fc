// Direct 2-D convolution as an implicit GEMM (kernels/conv2d.h), the variant for CPU Vulkan
// (lavapipe): Y[Cout, Ho, Wo] = act(W * X + b (+ residual)), X [Cin, H, W] read through texels,
// W packed on the host as Wt [Cin*KH*KW, Coutpad] (rgba32f: 4 output channels of one tap per
// texel), no im2col buffer.
//
// Each invocation owns CO output channels x PX consecutive output pixels of one row in registers.
// For every (ci, ky) it fetches the input window those pixels need along x once,
// (PX - 1) * SW + (KW - 1) * DW + 1 values (10 for a 3x3 stride-1 kernel at PX = 8), and reuses
// it for all KW taps; when W % 4 == 0 the window comes in rgba32f texels (3 fetches instead of
// 10). Invocations along x take consecutive pixel blocks, so lavapipe's SIMD lanes read
// neighbouring input and share the same weight texels. No shared memory, no barriers (they cost
// more than they save on lavapipe, bench/RESULTS.md). Every loop has a specialisation-constant
// bound and is marked [[unroll]]: without it lavapipe keeps the loops and the window arrays in
// memory, 2-2.5x slower.
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const int KH = 3;
layout(constant_id = 3) const int KW = 3;
layout(constant_id = 4) const int SH = 1;
layout(constant_id = 5) const int SW = 1;
layout(constant_id = 6) const int DH = 1;
layout(constant_id = 7) const int DW = 1;
layout(constant_id = 8) const int ACT = 0;  // 0 none, 1 ReLU, 2 PReLU (one shared slope)
layout(constant_id = 9) const bool RESIDUAL = false;
// Register block: CO output channels x PX pixels per invocation (CO and PX multiples of 4).
layout(constant_id = 10) const int CO = 8;
layout(constant_id = 11) const int PX = 8;
// X read as rgba32f (W % 4 == 0): the window then starts OFF floats into its first texel, the
// same for every invocation because ox0 * SW is a multiple of 4, and takes NT texel fetches.
layout(constant_id = 12) const bool X_VEC4 = false;
layout(constant_id = 13) const int OFF = 0;  // (-pad_w) mod 4
// The widest window the host allows: (PX - 1) * SW + (KW - 1) * DW + 1 <= MAX_WIN.
const int MAX_WIN = 48;
const int WIN = (PX - 1) * SW + (KW - 1) * DW + 1;
const int NT = (OFF + WIN + 3) / 4;

// Texel formats: rgba32f / r32f, or rgba16f / r16f in the fp16 variant.
layout(binding = 0) uniform textureBuffer X;   // Cin x H x W, rgba32f (X_VEC4) or r32f
layout(binding = 1) uniform textureBuffer Wt;  // (Cin*KH*KW) x Coutpad, rgba32f
layout(binding = 2) readonly buffer Bias { feature_t bias[]; };     // Coutpad
layout(binding = 3) readonly buffer Res { feature_t res[]; };       // Cout x Ho x Wo (if RESIDUAL)
layout(binding = 4) readonly buffer Slope { feature_t slope[]; };   // [1] (if ACT == 2)
layout(binding = 5) writeonly buffer Y { feature_t y[]; };          // Cout x Ho x Wo

layout(push_constant) uniform Push {
  int Cin;
  int H;
  int W;
  int Cout;
  int Ho;
  int Wo;
  int pad_h;
  int pad_w;
  int coutpad4;  // Coutpad / 4: texels per tap
  int blocks_x;  // ceil(Wo / PX)
  int count;     // Ho * blocks_x
} p;


void main() {
  const int idx = int(gl_GlobalInvocationID.x);
  const int co0 = int(gl_GlobalInvocationID.y) * CO;
  if (idx >= p.count || co0 >= p.Cout) return;
  const int oy = idx / p.blocks_x;
  const int ox0 = (idx - oy * p.blocks_x) * PX;
  const int iy0 = oy * SH - p.pad_h;
  const int ix0 = ox0 * SW - p.pad_w;

  // Window columns clamped into the row, and 0/1 masks for the zero padding: they depend only on
  // this invocation's pixels, not on ci or ky, so they are computed once.
  int col[MAX_WIN];
  float inside[MAX_WIN];
  [[unroll]] for (int i = 0; i < WIN; ++i) {
    const int c = ix0 + i;
    col[i] = clamp(c, 0, p.W - 1);
    inside[i] = c >= 0 && c < p.W ? 1.0 : 0.0;
  }

  vec4 acc[CO][PX / 4];
  [[unroll]] for (int i = 0; i < CO; ++i) {
    const float b = float(bias[co0 + i]);
    [[unroll]] for (int h = 0; h < PX / 4; ++h) acc[i][h] = vec4(b);
  }

  const int plane = p.H * p.W;
  const int x_last = p.Cin * plane / 4 - 1;
  int wt = co0 / 4;  // texel of tap (ci, ky, 0)
  for (int ci = 0; ci < p.Cin; ++ci) {
    [[unroll]] for (int ky = 0; ky < KH; ++ky, wt += KW * p.coutpad4) {
      const int iy = iy0 + ky * DH;
      if (iy < 0 || iy >= p.H) continue;
      const int row = ci * plane + iy * p.W;
      float win[MAX_WIN];
      if (X_VEC4) {
        // Texels t0 .. t0 + NT - 1 of the row; those past either end of X are clamped (their
        // values are outside the row and masked).
        const int t0 = (row + ix0 - OFF) / 4;
        vec4 tex[MAX_WIN / 4 + 1];
        [[unroll]] for (int j = 0; j < NT; ++j) tex[j] = texelFetch(X, clamp(t0 + j, 0, x_last));
        [[unroll]] for (int i = 0; i < WIN; ++i)
          win[i] = tex[(OFF + i) / 4][(OFF + i) % 4] * inside[i];
      } else {
        [[unroll]] for (int i = 0; i < WIN; ++i)
          win[i] = texelFetch(X, row + col[i]).r * inside[i];
      }
      [[unroll]] for (int kx = 0; kx < KW; ++kx) {
        const int t = wt + kx * p.coutpad4;
        const int o = kx * DW;
        vec4 xv[PX / 4];
        [[unroll]] for (int h = 0; h < PX / 4; ++h)
          xv[h] = vec4(win[o + (4 * h) * SW], win[o + (4 * h + 1) * SW],
                       win[o + (4 * h + 2) * SW], win[o + (4 * h + 3) * SW]);
        [[unroll]] for (int g = 0; g < CO / 4; ++g) {
          const vec4 w = texelFetch(Wt, t + g);
          [[unroll]] for (int h = 0; h < PX / 4; ++h) {
            acc[4 * g + 0][h] += w.x * xv[h];
            acc[4 * g + 1][h] += w.y * xv[h];
            acc[4 * g + 2][h] += w.z * xv[h];
            acc[4 * g + 3][h] += w.w * xv[h];
          }
        }
      }
    }
  }

  const float s = ACT == 2 ? float(slope[0]) : 0.0;
  const int out_plane = p.Ho * p.Wo;
  [[unroll]] for (int i = 0; i < CO; ++i) {
    const int co = co0 + i;
    if (co >= p.Cout) break;
    const int base = co * out_plane + oy * p.Wo + ox0;
    [[unroll]] for (int h = 0; h < PX / 4; ++h) {
      [[unroll]] for (int j = 0; j < 4; ++j) {
        const int ox = ox0 + 4 * h + j;
        if (ox >= p.Wo) break;
        float v = acc[i][h][j];
        if (RESIDUAL) v += float(res[base + 4 * h + j]);
        if (ACT == 1) v = max(v, 0.0);
        if (ACT == 2) v = v > 0.0 ? v : s * v;
        y[base + 4 * h + j] = STORE(v);
      }
    }
  }
}
