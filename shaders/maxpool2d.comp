// 2-D max pooling (kernels/maxpool2d.h), PyTorch's MaxPool2d: padded positions are skipped (they
// are -inf), a NaN in the window wins. One invocation per output element on a 3-D grid (x, y,
// channel: no integer division per element), the window size specialised and unrolled (1.65x on
// lavapipe), the input read through r32f texels.
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int KH = 3;
layout(constant_id = 2) const int KW = 3;

layout(binding = 0) uniform textureBuffer X;            // C x H x W, r32f (r16f in the fp16 variant)
layout(binding = 1) writeonly buffer Y { feature_t y[]; };  // C x Ho x Wo

layout(push_constant) uniform Push {
  int H;
  int W;
  int Ho;
  int Wo;
  int sh, sw, ph, pw, dh, dw;
} p;

void main() {
  const int ox = int(gl_GlobalInvocationID.x);
  const int oy = int(gl_GlobalInvocationID.y);
  const int c = int(gl_GlobalInvocationID.z);
  if (ox >= p.Wo) return;
  const int i = (c * p.Ho + oy) * p.Wo + ox;
  const int plane = c * p.H * p.W;
  float m = uintBitsToFloat(0xff800000u);  // -inf
  [[unroll]] for (int ky = 0; ky < KH; ++ky) {
    const int iy = oy * p.sh - p.ph + ky * p.dh;
    if (iy < 0 || iy >= p.H) continue;
    [[unroll]] for (int kx = 0; kx < KW; ++kx) {
      const int ix = ox * p.sw - p.pw + kx * p.dw;
      if (ix < 0 || ix >= p.W) continue;
      const float v = texelFetch(X, plane + iy * p.W + ix).r;
      if (v > m || isnan(v)) m = v;
    }
  }
  y[i] = STORE(m);
}
