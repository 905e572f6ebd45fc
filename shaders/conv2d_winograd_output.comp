// Winograd F(TILE x TILE, 3 x 3) output transform (kernels/conv2d_winograd.h): for every output
// channel co and tile t of one band, the A x A products m[e] = M[e * mstride + co * Tpad + t]
// (A = TILE + 2, e = i * A + j) become the TILE x TILE outputs A^T m A, plus the bias, the
// optional residual and the activation, written where they fall inside Ho x Wo.
#version 450
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int TILE = 4;
layout(constant_id = 2) const int ACT = 0;  // 0 none, 1 ReLU, 2 PReLU (one shared slope)
layout(constant_id = 3) const bool RESIDUAL = false;

layout(binding = 0) uniform textureBuffer M;                 // A*A components x mstride, r32f
layout(binding = 1) readonly buffer Bias { feature_t bias[]; };  // Cout (or more)
layout(binding = 2) readonly buffer Res { feature_t res[]; };    // Cout x Ho x Wo (if RESIDUAL)
layout(binding = 3) readonly buffer Slope { feature_t slope[]; };  // [1] (if ACT == 2)
layout(binding = 4) writeonly buffer Y { feature_t y[]; };       // Cout x Ho x Wo

layout(push_constant) uniform Push {
  int Cout;
  int Ho;
  int Wo;
  int tiles_x;
  int row0;
  int T;
  int Tpad;
  int mstride;
} p;

const int A = TILE + 2;

// A^T applied to one column (or row) of the products: 6 (or 4) values to 4 (or 2).
void transform(inout float d[6]) {
  if (TILE == 2) {
    const float o0 = d[0] + d[1] + d[2];
    const float o1 = d[1] - d[2] - d[3];
    d[0] = o0; d[1] = o1;
  } else {
    const float a = d[1] + d[2], b = d[1] - d[2];
    const float c = d[3] + d[4], e = d[3] - d[4];
    const float o0 = d[0] + a + c;
    const float o1 = b + 2.0 * e;
    const float o2 = a + 4.0 * c;
    const float o3 = b + 8.0 * e + d[5];
    d[0] = o0; d[1] = o1; d[2] = o2; d[3] = o3;
  }
}

void main() {
  const int t = int(gl_GlobalInvocationID.x);
  const int co = int(gl_GlobalInvocationID.y);
  if (t >= p.T || co >= p.Cout) return;
  const int ty = p.row0 + t / p.tiles_x;
  const int tx = t - (t / p.tiles_x) * p.tiles_x;
  const int src = co * p.Tpad + t;

  float d[6][6];
  [[unroll]] for (int i = 0; i < A; ++i)
    [[unroll]] for (int j = 0; j < A; ++j) d[i][j] = texelFetch(M, (i * A + j) * p.mstride + src).r;
  [[unroll]] for (int j = 0; j < A; ++j) {
    float c[6];
    [[unroll]] for (int i = 0; i < A; ++i) c[i] = d[i][j];
    transform(c);
    [[unroll]] for (int i = 0; i < TILE; ++i) d[i][j] = c[i];
  }
  const float b = float(bias[co]);
  const float s = ACT == 2 ? float(slope[0]) : 0.0;
  [[unroll]] for (int i = 0; i < TILE; ++i) {
    const int oy = ty * TILE + i;
    if (oy >= p.Ho) break;
    float r[6];
    [[unroll]] for (int j = 0; j < A; ++j) r[j] = d[i][j];
    transform(r);
    [[unroll]] for (int j = 0; j < TILE; ++j) {
      const int ox = tx * TILE + j;
      if (ox >= p.Wo) break;
      const int o = (co * p.Ho + oy) * p.Wo + ox;
      float v = r[j] + b;
      if (RESIDUAL) v += float(res[o]);
      if (ACT == 1) v = max(v, 0.0);
      if (ACT == 2) v = v > 0.0 ? v : s * v;
      y[o] = STORE(v);
    }
  }
}
