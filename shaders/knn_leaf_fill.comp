// knn_normals, build step 3 (shaders/include/knn_grid.glsl): every leaf writes its entries from
// its first one (`offsets`, the exclusive scan of step 1's counts) in raster order, a sampled
// pixel once per copy, and its bounding box with the entry range as the level-0 node. One
// invocation per leaf: its loops visit the TILE^2 pixels and write the copies (at most the
// sampled N in all, kernels/knn_normals.cpp bounds it).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "knn_grid.glsl"
layout(constant_id = 1) const bool SAMPLED = false;
layout(constant_id = 2) const int TILE_SHIFT = 2;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };         // [3, H, W]
layout(binding = 1) readonly buffer Member { int member[]; };     // [H, W] (SAMPLED)
layout(binding = 2) readonly buffer Offsets { int offsets[]; };   // [leaves]
layout(binding = 3) writeonly buffer Entries { vec4 entries[]; };  // [entries]
layout(binding = 4) writeonly buffer Boxes { vec4 boxes[]; };      // [2 nodes]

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
  const uint pixels = p.width * p.height;
  const int begin = offsets[leaf];
  int e = begin;
  vec3 lo = vec3(kInf), hi = vec3(-kInf);
  for (int i = 0; i < tile * tile; ++i) {
    const int u = u0 + (i & (tile - 1)), v = v0 + (i >> TILE_SHIFT);
    if (u >= u1 || v >= v1) continue;
    const int q = v * w + u;
    const vec3 pt = vec3(xyz[q], xyz[pixels + q], xyz[2 * pixels + q]);
    const int copies = SAMPLED ? member[q] : (pt.z > 0.0 ? 1 : 0);
    if (copies == 0) continue;
    lo = min(lo, pt);
    hi = max(hi, pt);
    const vec4 entry = vec4(pt, intBitsToFloat(q));
    for (int c = 0; c < copies; ++c) entries[e + c] = entry;
    e += copies;
  }
  boxes[2 * leaf] = vec4(lo, intBitsToFloat(begin));
  boxes[2 * leaf + 1] = vec4(hi, intBitsToFloat(e));
}
