// Bilinear resampling (kernels/upsample_bilinear.h) with PyTorch's source coordinates: the host
// passes the factor r per axis (area_pixel_compute_scale); src = r * dst with align_corners, else
// max(r * (dst + 0.5) - 0.5, 0). One invocation per output element on a 3-D grid (x, y, channel:
// a flat index cost lavapipe three integer divisions per element, run one lane at a time, and
// made the op 1.9x slower), the input read through r32f texels.
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool ALIGN_CORNERS = false;

layout(binding = 0) uniform textureBuffer X;            // C x H x W, r32f (r16f in the fp16 variant)
layout(binding = 1) writeonly buffer Y { feature_t y[]; };  // C x Ho x Wo

layout(push_constant) uniform Push {
  int H;
  int W;
  int Ho;
  int Wo;
  float rh;
  float rw;
} p;

float source(float r, int dst) {
  return ALIGN_CORNERS ? r * float(dst) : max(r * (float(dst) + 0.5) - 0.5, 0.0);
}

void main() {
  const int ox = int(gl_GlobalInvocationID.x);
  const int oy = int(gl_GlobalInvocationID.y);
  const int c = int(gl_GlobalInvocationID.z);
  if (ox >= p.Wo) return;
  const int i = (c * p.Ho + oy) * p.Wo + ox;
  const float sy = source(p.rh, oy);
  const float sx = source(p.rw, ox);
  const int y0 = int(sy);
  const int x0 = int(sx);
  const int y1 = y0 < p.H - 1 ? y0 + 1 : y0;
  const int x1 = x0 < p.W - 1 ? x0 + 1 : x0;
  const float ly = sy - float(y0);
  const float lx = sx - float(x0);
  const int plane = c * p.H * p.W;
  const float top = (1.0 - lx) * texelFetch(X, plane + y0 * p.W + x0).r + lx * texelFetch(X, plane + y0 * p.W + x1).r;
  const float bottom = (1.0 - lx) * texelFetch(X, plane + y1 * p.W + x0).r + lx * texelFetch(X, plane + y1 * p.W + x1).r;
  y[i] = STORE((1.0 - ly) * top + ly * bottom);
}
