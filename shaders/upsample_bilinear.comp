// Bilinear resampling (kernels/upsample_bilinear.h) with PyTorch's source coordinates: the host
// passes the factor r per axis (area_pixel_compute_scale); src = r * dst with align_corners, else
// max(r * (dst + 0.5) - 0.5, 0). One invocation per output element.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const bool ALIGN_CORNERS = false;

layout(binding = 0) readonly buffer X { float x[]; };   // C x H x W
layout(binding = 1) writeonly buffer Y { float y[]; };  // C x Ho x Wo

layout(push_constant) uniform Push {
  int count;  // C * Ho * Wo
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
  const int i = int(flat_index());
  if (i >= p.count) return;
  const int ox = i % p.Wo;
  const int oy = (i / p.Wo) % p.Ho;
  const int c = i / (p.Wo * p.Ho);
  const float sy = source(p.rh, oy);
  const float sx = source(p.rw, ox);
  const int y0 = int(sy);
  const int x0 = int(sx);
  const int y1 = y0 < p.H - 1 ? y0 + 1 : y0;
  const int x1 = x0 < p.W - 1 ? x0 + 1 : x0;
  const float ly = sy - float(y0);
  const float lx = sx - float(x0);
  const int plane = c * p.H * p.W;
  const float top = (1.0 - lx) * x[plane + y0 * p.W + x0] + lx * x[plane + y0 * p.W + x1];
  const float bottom = (1.0 - lx) * x[plane + y1 * p.W + x0] + lx * x[plane + y1 * p.W + x1];
  y[i] = (1.0 - ly) * top + ly * bottom;
}
