// Adaptive 2-D average pooling (kernels/adaptive_avgpool2d.h), PyTorch's bins: output i of s
// over a side of length L averages input [floor(i L / s), ceil((i + 1) L / s)). One invocation
// per output element; the pools are small (the PSP's 1, 2, 3 and 6) and the sums long, so each
// invocation loops over its bin.
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { feature_t x[]; };   // C x H x W
layout(binding = 1) writeonly buffer Y { feature_t y[]; };  // C x oh x ow

layout(push_constant) uniform Push {
  int count;  // C * oh * ow
  int H;
  int W;
  int oh;
  int ow;
} p;

void main() {
  const int i = int(flat_index());
  if (i >= p.count) return;
  const int bx = i % p.ow;
  const int by = (i / p.ow) % p.oh;
  const int c = i / (p.ow * p.oh);
  const int y0 = (by * p.H) / p.oh;
  const int y1 = ((by + 1) * p.H + p.oh - 1) / p.oh;
  const int x0 = (bx * p.W) / p.ow;
  const int x1 = ((bx + 1) * p.W + p.ow - 1) / p.ow;
  const int plane = c * p.H * p.W;
  float sum = 0.0;
  for (int yy = y0; yy < y1; ++yy) {
    // One partial sum per row keeps the rounding error of long bins down.
    float row = 0.0;
    for (int xx = x0; xx < x1; ++xx) row += float(x[plane + yy * p.W + xx]);
    sum += row;
  }
  y[i] = STORE(sum / float((y1 - y0) * (x1 - x0)));
}
