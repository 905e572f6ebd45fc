// ip_basic, steps 1-2: invert valid depths (d > 0.01: max_depth - d) and dilate each depth band
// with its own cross kernel (near <= 1 m: 7, medium <= 2 m: 5, far: 3; pixels outside the image do
// not take part); where a band's dilation exceeds 0.01 it replaces the value, far first, near
// last.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "fill_depth.glsl"

layout(binding = 0) readonly buffer Depth { float depth[]; };  // metres
layout(binding = 1) writeonly buffer Out { float result[]; };

float inverted_in_band(int x, int y, int band) {
  const float d = depth[y * int(p.width) + x];
  const bool in_band = band == 0 ? (d > 0.01 && d <= 1.0) : band == 1 ? (d > 1.0 && d <= 2.0)
                                                                        : d > 2.0;
  return in_band ? p.max_depth - d : 0.0;
}

// Dilation of the band's masked, inverted image with a cross of half size r.
float cross_dilate(int x, int y, int band, int r) {
  float m = -1.0 / 0.0;
  for (int k = -r; k <= r; ++k) {
    if (x + k >= 0 && x + k < int(p.width)) m = max(m, inverted_in_band(x + k, y, band));
    if (k != 0 && y + k >= 0 && y + k < int(p.height)) m = max(m, inverted_in_band(x, y + k, band));
  }
  return m;
}

void main() {
  const uint i = flat_index();
  if (i >= p.width * p.height) return;
  const int x = int(i % p.width), y = int(i / p.width);
  const float d = depth[i];
  float v = d > 0.01 ? p.max_depth - d : d;
  const float far = cross_dilate(x, y, 2, 1);
  const float med = cross_dilate(x, y, 1, 2);
  const float near = cross_dilate(x, y, 0, 3);
  if (far > 0.01) v = far;
  if (med > 0.01) v = med;
  if (near > 0.01) v = near;
  result[i] = v;
}
