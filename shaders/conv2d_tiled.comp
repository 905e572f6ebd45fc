// Direct 2-D convolution as an implicit GEMM, the same contract as conv2d.comp (X [Cin, H, W],
// Wt [Cin*KH*KW, Coutpad], bias [Coutpad], optional residual and PReLU slope, Y [Cout, Ho, Wo]),
// for GPUs: the GEMM M = Cout, N = Ho*Wo, K = Cin*KH*KW is tiled like gemm_tiled.comp. A
// workgroup of 16 x 8 invocations computes 64 output channels x 64 output pixels, staging 16-deep
// slices of the weights and of the implicit im2col matrix (gathered from X with the padding
// applied, never stored) in 8 KiB of shared memory; each invocation accumulates 8 x 4 outputs.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x = 16, local_size_y = 8) in;
layout(constant_id = 0) const int KH = 3;
layout(constant_id = 1) const int KW = 3;
layout(constant_id = 2) const int SH = 1;
layout(constant_id = 3) const int SW = 1;
layout(constant_id = 4) const int DH = 1;
layout(constant_id = 5) const int DW = 1;
layout(constant_id = 6) const int ACT = 0;  // 0 none, 1 ReLU, 2 PReLU (one shared slope)
layout(constant_id = 7) const bool RESIDUAL = false;

layout(binding = 0) readonly buffer X { feature_t x[]; };
layout(binding = 1) readonly buffer Wt { feature_t wt[]; };
layout(binding = 2) readonly buffer Bias { feature_t bias[]; };
layout(binding = 3) readonly buffer Res { feature_t res[]; };
layout(binding = 4) readonly buffer Slope { feature_t slope[]; };
layout(binding = 5) writeonly buffer Y { feature_t y[]; };

layout(push_constant) uniform Push {
  int Cin;
  int H;
  int W;
  int Cout;
  int Ho;
  int Wo;
  int pad_h;
  int pad_w;
  int coutpad;
  int K;  // Cin * KH * KW
  int N;  // Ho * Wo
} p;

const int BM = 64;
const int BN = 64;
const int BK = 16;
const int THREADS = 128;

shared vec4 w_tile[BK][BM / 4];
shared vec4 x_tile[BK][BN / 4];

// One element of the implicit im2col matrix: tap k of output pixel n, 0 in the padding.
float im2col(int k, int n) {
  if (k >= p.K || n >= p.N) return 0.0;
  const int ci = k / (KH * KW);
  const int r = k - ci * (KH * KW);
  const int ky = r / KW;
  const int kx = r - ky * KW;
  const int oy = n / p.Wo;
  const int ox = n - oy * p.Wo;
  const int iy = oy * SH - p.pad_h + ky * DH;
  const int ix = ox * SW - p.pad_w + kx * DW;
  if (iy < 0 || iy >= p.H || ix < 0 || ix >= p.W) return 0.0;
  return float(x[(ci * p.H + iy) * p.W + ix]);
}

void main() {
  const int tx = int(gl_LocalInvocationID.x);  // 0..15: 4 pixels each
  const int ty = int(gl_LocalInvocationID.y);  // 0..7: 8 output channels each
  const int tid = ty * 16 + tx;
  const int m_base = int(gl_WorkGroupID.y) * BM;
  const int n_base = int(gl_WorkGroupID.x) * BN;

  vec4 acc[8];
  for (int i = 0; i < 8; ++i) {
    const int m = m_base + ty * 8 + i;
    acc[i] = vec4(m < p.coutpad ? float(bias[m]) : 0.0);
  }

  for (int k0 = 0; k0 < p.K; k0 += BK) {
    for (int r = 0; r < 2; ++r) {
      const int e = tid + r * THREADS;  // vec4 index in the tile
      const int kk = e / (BM / 4);
      const int c4 = (e % (BM / 4)) * 4;
      const int k = k0 + kk;
      vec4 wv = vec4(0.0);
      const int m = m_base + c4;
      if (k < p.K && m < p.coutpad) {  // coutpad is a multiple of 8: m..m+3 are in range
        const int wbase = k * p.coutpad + m;
        wv = vec4(float(wt[wbase]), float(wt[wbase + 1]), float(wt[wbase + 2]), float(wt[wbase + 3]));
      }
      const int n = n_base + c4;
      w_tile[kk][c4 / 4] = wv;
      x_tile[kk][c4 / 4] = vec4(im2col(k, n), im2col(k, n + 1), im2col(k, n + 2), im2col(k, n + 3));
    }
    barrier();
    for (int kk = 0; kk < BK; ++kk) {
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

  const float s = ACT == 2 ? float(slope[0]) : 0.0;
  const int n0 = n_base + tx * 4;
  for (int i = 0; i < 8; ++i) {
    const int m = m_base + ty * 8 + i;
    if (m >= p.Cout) break;
    for (int j = 0; j < 4; ++j) {
      const int n = n0 + j;
      if (n >= p.N) break;
      const int o = m * p.N + n;
      float v = acc[i][j];
      if (RESIDUAL) v += float(res[o]);
      if (ACT == 1) v = max(v, 0.0);
      if (ACT == 2) v = v > 0.0 ? v : s * v;
      y[o] = STORE(v);
    }
  }
}
