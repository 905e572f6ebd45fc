// ip_basic: a 5 x 5 median (OpenCV medianBlur: replicated border) written into the valid pixels
// (> 0.01; MODE 1: and at or below the column's top row); elsewhere the value is copied. The
// median is the 13th smallest of the 25 values, found by counting.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "fill_depth.glsl"
layout(constant_id = 1) const int MODE = 0;

layout(binding = 0) readonly buffer In { float src[]; };
layout(binding = 1) readonly buffer Top { int top[]; };
layout(binding = 2) writeonly buffer Out { float result[]; };

void main() {
  const uint i = flat_index();
  if (i >= p.width * p.height) return;
  const int x = int(i % p.width), y = int(i / p.width);
  const float v = src[i];
  if (!(v > 0.01) || (MODE == 1 && !below_top(x, y, top[x]))) {
    result[i] = v;
    return;
  }
  float w[25];
  for (int k = 0; k < 25; ++k) {
    const int xx = clamp(x + k % 5 - 2, 0, int(p.width) - 1);
    const int yy = clamp(y + k / 5 - 2, 0, int(p.height) - 1);
    w[k] = src[yy * int(p.width) + xx];
  }
  float median = v;
  for (int a = 0; a < 25; ++a) {
    int less = 0, equal = 0;
    for (int b = 0; b < 25; ++b) {
      less += w[b] < w[a] ? 1 : 0;
      equal += w[b] == w[a] ? 1 : 0;
    }
    if (less <= 12 && 12 < less + equal) {
      median = w[a];
      break;
    }
  }
  result[i] = median;
}
