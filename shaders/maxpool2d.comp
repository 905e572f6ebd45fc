// 2-D max pooling (kernels/maxpool2d.h), PyTorch's MaxPool2d: padded positions are skipped (they
// are -inf), a NaN in the window wins. One invocation per output element.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float x[]; };   // C x H x W
layout(binding = 1) writeonly buffer Y { float y[]; };  // C x Ho x Wo

layout(push_constant) uniform Push {
  int count;  // C * Ho * Wo
  int H;
  int W;
  int Ho;
  int Wo;
  int kh, kw, sh, sw, ph, pw, dh, dw;
} p;

void main() {
  const int i = int(flat_index());
  if (i >= p.count) return;
  const int ox = i % p.Wo;
  const int oy = (i / p.Wo) % p.Ho;
  const int c = i / (p.Wo * p.Ho);
  const int plane = c * p.H * p.W;
  float m = uintBitsToFloat(0xff800000u);  // -inf
  for (int ky = 0; ky < p.kh; ++ky) {
    const int iy = oy * p.sh - p.ph + ky * p.dh;
    if (iy < 0 || iy >= p.H) continue;
    for (int kx = 0; kx < p.kw; ++kx) {
      const int ix = ox * p.sw - p.pw + kx * p.dw;
      if (ix < 0 || ix >= p.W) continue;
      const float v = x[plane + iy * p.W + ix];
      if (v > m || isnan(v)) m = v;
    }
  }
  y[i] = m;
}
