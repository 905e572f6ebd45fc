// ip_basic: a dilation (max) or erosion (min) with a full SIZE x SIZE kernel; pixels outside the
// image do not take part (OpenCV's default border for morphology). MODE 0 writes the result
// everywhere; MODE 1 only into empty pixels (< 0.01) at or below the column's top row; MODE 2
// into pixels that are not valid (<= 0.01) at or below it; elsewhere the value is copied.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "fill_depth.glsl"
layout(constant_id = 1) const bool ERODE = false;
layout(constant_id = 2) const int SIZE = 5;
layout(constant_id = 3) const int MODE = 0;

layout(binding = 0) readonly buffer In { float src[]; };
layout(binding = 1) readonly buffer Top { int top[]; };  // [W] (MODE 1, 2)
layout(binding = 2) writeonly buffer Out { float result[]; };

void main() {
  const uint i = flat_index();
  if (i >= p.width * p.height) return;
  const int x = int(i % p.width), y = int(i / p.width);
  const float v = src[i];
  if (MODE == 1 && !(v < 0.01 && below_top(x, y, top[x]))) {
    result[i] = v;
    return;
  }
  if (MODE == 2 && !(!(v > 0.01) && below_top(x, y, top[x]))) {
    result[i] = v;
    return;
  }
  const int r = SIZE / 2;
  float m = ERODE ? 1.0 / 0.0 : -1.0 / 0.0;
  for (int dy = -r; dy <= r; ++dy) {
    const int yy = y + dy;
    if (yy < 0 || yy >= int(p.height)) continue;
    for (int dx = -r; dx <= r; ++dx) {
      const int xx = x + dx;
      if (xx < 0 || xx >= int(p.width)) continue;
      const float s = src[yy * int(p.width) + xx];
      m = ERODE ? min(m, s) : max(m, s);
    }
  }
  result[i] = m;
}
