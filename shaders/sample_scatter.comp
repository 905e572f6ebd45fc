// Sampling: the pixel of every valid rank (ranks are raster order), M into the info, and the
// per-pixel and per-rank arrays cleared for the passes that follow.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "sample_points.glsl"

layout(binding = 0) readonly buffer Flags { int flags[]; };
layout(binding = 1) readonly buffer Rank { int rank[]; };
layout(binding = 2) readonly buffer Sums { int sums[]; };
layout(binding = 3) writeonly buffer PixelOf { int pixel_of[]; };  // [P] by rank
layout(binding = 4) writeonly buffer Selected { int selected[]; };  // [P] by rank
layout(binding = 5) writeonly buffer Member { int member[]; };      // [P] by pixel
layout(binding = 6) writeonly buffer Info { int info[]; };

void main() {
  const uint i = flat_index();
  if (i == 0) {
    const int m = sums[p.blocks];
    info[kInfoValid] = m;
    info[kInfoTooFew] = m < int(p.min_points) ? 1 : 0;
    info[kInfoSampled] = int(p.n);
    info[kInfoMinPoints] = int(p.min_points);
  }
  if (i >= p.pixels) return;
  if (flags[i] != 0) pixel_of[rank[i]] = int(i);
  selected[i] = 0;
  member[i] = 0;
}
