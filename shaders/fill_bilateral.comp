// ip_basic, last steps: OpenCV's bilateralFilter(d = 5, sigma colour 0.5, sigma space 2.0) (the
// 13 offsets within radius 2, reflect-101 border, exact exp where OpenCV interpolates a table)
// written into the pixels that were valid before the last median (> 0.01 and at or below the top
// row), then the inversion undone: valid values v become max_depth - v, metres again.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "fill_depth.glsl"

layout(binding = 0) readonly buffer Before { float before[]; };  // the mask's source
layout(binding = 1) readonly buffer In { float src[]; };         // after the median
layout(binding = 2) readonly buffer Top { int top[]; };
layout(binding = 3) writeonly buffer Out { float result[]; };    // metres

int reflect101(int v, int n) {
  if (n == 1) return 0;
  if (v < 0) v = -v;
  if (v >= n) v = 2 * n - 2 - v;
  return v;
}

void main() {
  const uint i = flat_index();
  if (i >= p.width * p.height) return;
  const int x = int(i % p.width), y = int(i / p.width);
  float v = src[i];
  if (before[i] > 0.01 && below_top(x, y, top[x])) {
    const float colour = -0.5 / (0.5 * 0.5);
    const float space = -0.5 / (2.0 * 2.0);
    float sum = 0.0, wsum = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        if (dx * dx + dy * dy > 4) continue;
        const int xx = reflect101(x + dx, int(p.width)), yy = reflect101(y + dy, int(p.height));
        const float s = src[yy * int(p.width) + xx];
        const float w = exp(float(dx * dx + dy * dy) * space + (s - v) * (s - v) * colour);
        sum += w * s;
        wsum += w;
      }
    }
    v = sum / wsum;
  }
  result[i] = v > 0.01 ? p.max_depth - v : v;
}
