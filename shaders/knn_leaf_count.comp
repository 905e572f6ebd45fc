// knn_normals, build step 1 (shaders/include/knn_grid.glsl): how many entries each leaf holds,
// its valid pixels (full cloud) or the copies of its sampled pixels (SAMPLED: `member` counts
// how often a pixel was sampled). One invocation per leaf; its loop visits the leaf's TILE^2
// pixels.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "knn_grid.glsl"
layout(constant_id = 1) const bool SAMPLED = false;
layout(constant_id = 2) const int TILE_SHIFT = 2;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };       // [3, H, W]
layout(binding = 1) readonly buffer Member { int member[]; };   // [H, W] (SAMPLED)
layout(binding = 2) writeonly buffer Counts { int counts[]; };  // [leaves]

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint leaves_x;
  uint leaves;
} p;

void main() {
  const uint leaf = flat_index();
  if (leaf >= p.leaves) return;
  const int tile = 1 << TILE_SHIFT;
  const int u0 = int(leaf % p.leaves_x) * tile, v0 = int(leaf / p.leaves_x) * tile;
  const int u1 = min(u0 + tile, int(p.width)), v1 = min(v0 + tile, int(p.height));
  const int w = int(p.width);
  const uint z_row = 2 * p.width * p.height;
  int count = 0;
  for (int i = 0; i < tile * tile; ++i) {
    const int u = u0 + (i & (tile - 1)), v = v0 + (i >> TILE_SHIFT);
    if (u >= u1 || v >= v1) continue;
    const int q = v * w + u;
    count += SAMPLED ? member[q] : (xyz[z_row + q] > 0.0 ? 1 : 0);
  }
  counts[leaf] = count;
}
