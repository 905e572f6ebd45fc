// Sampling, more valid points than N: the first N order entries that name a valid rank mark it.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "sample_points.glsl"

layout(binding = 0) readonly buffer Order { int order[]; };
layout(binding = 1) readonly buffer Position { int position[]; };  // exclusive scan of MODE 1
layout(binding = 2) readonly buffer Info { int info[]; };
layout(binding = 3) writeonly buffer Selected { int selected[]; };

void main() {
  const uint i = flat_index();
  if (i >= p.pixels) return;
  const int r = order[i];
  if (info[kInfoValid] > int(p.n) && r < info[kInfoValid] && position[i] < int(p.n))
    selected[r] = 1;
}
