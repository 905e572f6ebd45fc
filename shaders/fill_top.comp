// ip_basic's top mask: per column, the first row whose value is valid (> 0.01); 0 when there is
// none (numpy's argmax of an all-false column).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "fill_depth.glsl"

layout(binding = 0) readonly buffer In { float src[]; };
layout(binding = 1) writeonly buffer Top { int top[]; };

void main() {
  const uint x = flat_index();
  if (x >= p.width) return;
  int row = 0;
  for (uint y = 0; y < p.height; ++y) {
    if (src[y * p.width + x] > 0.01) {
      row = int(y);
      break;
    }
  }
  top[x] = row;
}
