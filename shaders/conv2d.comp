// Direct 2-D convolution as an implicit GEMM (kernels/conv2d.h), the variant for CPU Vulkan
// (lavapipe): Y[Cout, Ho, Wo] = act(W * X + b (+ residual)), X [Cin, H, W] read as r32f texels,
// W packed on the host as Wt [Cin*KH*KW, Coutpad] (rgba32f: 8 output channels of one tap are two
// texels), no im2col buffer.
//
// Each invocation owns 8 output channels x 8 consecutive output pixels of one row (64 accumulators
// in registers). For every (ci, ky) it fetches the input window those 8 pixels need along x once,
// (8 - 1) * SW + (KW - 1) * DW + 1 values (10 for a 3x3 stride-1 kernel), and reuses it for all
// KW taps: a 3x3 kernel does 192 FMAs per 16 fetches. Invocations along x take consecutive pixel
// blocks, so lavapipe's SIMD lanes read neighbouring input and share the same weight texels. No
// shared memory, no barriers (they cost more than they save on lavapipe, bench/RESULTS.md).
#version 450
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const int KH = 3;
layout(constant_id = 3) const int KW = 3;
layout(constant_id = 4) const int SH = 1;
layout(constant_id = 5) const int SW = 1;
layout(constant_id = 6) const int DH = 1;
layout(constant_id = 7) const int DW = 1;
layout(constant_id = 8) const int ACT = 0;  // 0 none, 1 ReLU, 2 PReLU (one shared slope)
layout(constant_id = 9) const bool RESIDUAL = false;

layout(binding = 0) uniform textureBuffer X;   // Cin x H x W, r32f
layout(binding = 1) uniform textureBuffer Wt;  // (Cin*KH*KW) x Coutpad, rgba32f
layout(binding = 2) readonly buffer Bias { float bias[]; };     // Coutpad
layout(binding = 3) readonly buffer Res { float res[]; };       // Cout x Ho x Wo (if RESIDUAL)
layout(binding = 4) readonly buffer Slope { float slope[]; };   // [1] (if ACT == 2)
layout(binding = 5) writeonly buffer Y { float y[]; };          // Cout x Ho x Wo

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
  int blocks_x;  // ceil(Wo / 8)
  int count;     // Ho * blocks_x
} p;

const int PX = 8;
// The widest window the host allows: (PX - 1) * SW + (KW - 1) * DW + 1 <= MAX_WIN.
const int MAX_WIN = 32;
const int WIN = (PX - 1) * SW + (KW - 1) * DW + 1;

void main() {
  const int idx = int(gl_GlobalInvocationID.x);
  const int co0 = int(gl_GlobalInvocationID.y) * 8;
  if (idx >= p.count || co0 >= p.Cout) return;
  const int oy = idx / p.blocks_x;
  const int ox0 = (idx - oy * p.blocks_x) * PX;
  const int iy0 = oy * SH - p.pad_h;
  const int ix0 = ox0 * SW - p.pad_w;

  // Window columns clamped into the row, and 0/1 masks for the zero padding: they depend only on
  // this invocation's pixels, not on ci or ky, so they are computed once.
  int col[MAX_WIN];
  float inside[MAX_WIN];
  for (int i = 0; i < WIN; ++i) {
    const int c = ix0 + i;
    col[i] = clamp(c, 0, p.W - 1);
    inside[i] = c >= 0 && c < p.W ? 1.0 : 0.0;
  }

  vec4 acc[8][2];
  for (int i = 0; i < 8; ++i) {
    const float b = bias[co0 + i];
    acc[i][0] = vec4(b);
    acc[i][1] = vec4(b);
  }

  const int plane = p.H * p.W;
  int wt = co0 / 4;  // texel of tap (ci, ky, 0)
  for (int ci = 0; ci < p.Cin; ++ci) {
    for (int ky = 0; ky < KH; ++ky, wt += KW * p.coutpad4) {
      const int iy = iy0 + ky * DH;
      if (iy < 0 || iy >= p.H) continue;
      const int row = ci * plane + iy * p.W;
      float win[MAX_WIN];
      for (int i = 0; i < WIN; ++i) win[i] = texelFetch(X, row + col[i]).r * inside[i];
      for (int kx = 0; kx < KW; ++kx) {
        const int t = wt + kx * p.coutpad4;
        const vec4 w0 = texelFetch(Wt, t);
        const vec4 w1 = texelFetch(Wt, t + 1);
        const int o = kx * DW;
        const vec4 x0 = vec4(win[o], win[o + SW], win[o + 2 * SW], win[o + 3 * SW]);
        const vec4 x1 = vec4(win[o + 4 * SW], win[o + 5 * SW], win[o + 6 * SW], win[o + 7 * SW]);
        acc[0][0] += w0.x * x0; acc[0][1] += w0.x * x1;
        acc[1][0] += w0.y * x0; acc[1][1] += w0.y * x1;
        acc[2][0] += w0.z * x0; acc[2][1] += w0.z * x1;
        acc[3][0] += w0.w * x0; acc[3][1] += w0.w * x1;
        acc[4][0] += w1.x * x0; acc[4][1] += w1.x * x1;
        acc[5][0] += w1.y * x0; acc[5][1] += w1.y * x1;
        acc[6][0] += w1.z * x0; acc[6][1] += w1.z * x1;
        acc[7][0] += w1.w * x0; acc[7][1] += w1.w * x1;
      }
    }
  }

  const float s = ACT == 2 ? slope[0] : 0.0;
  const int out_plane = p.Ho * p.Wo;
  for (int i = 0; i < 8; ++i) {
    const int co = co0 + i;
    if (co >= p.Cout) break;
    const int base = co * out_plane + oy * p.Wo + ox0;
    for (int h = 0; h < 2; ++h) {
      for (int j = 0; j < 4; ++j) {
        const int ox = ox0 + 4 * h + j;
        if (ox >= p.Wo) break;
        float v = acc[i][h][j];
        if (RESIDUAL) v += res[base + 4 * h + j];
        if (ACT == 1) v = max(v, 0.0);
        if (ACT == 2) v = v > 0.0 ? v : s * v;
        y[base + 4 * h + j] = v;
      }
    }
  }
}
