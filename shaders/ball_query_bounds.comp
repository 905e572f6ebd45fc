// Bounding boxes of consecutive blocks of BLOCK points, for ball_query to skip whole blocks that no
// radius can reach (points in raster order make a block a compact strip of the image). Block b is
// points [b * BLOCK, min(N, (b + 1) * BLOCK)); bounds[b] = (min x, min y, min z, 0, max x, max y,
// max z, 0), read back as two rgba32f texels. One invocation per block.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint BLOCK = 32;
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Xyz;  // 3 x N, r32f
layout(binding = 1) writeonly buffer Bounds { vec4 bounds[]; };  // blocks x 2

layout(push_constant) uniform Push {
  uint n;
  uint blocks;
} p;

void main() {
  const uint b = flat_index();
  if (b >= p.blocks) return;
  const int n = int(p.n);
  const int first = int(b * BLOCK);
  const int last = min(n, first + int(BLOCK));
  vec3 lo = vec3(texelFetch(Xyz, first).r, texelFetch(Xyz, n + first).r,
                 texelFetch(Xyz, 2 * n + first).r);
  vec3 hi = lo;
  for (int k = first + 1; k < last; ++k) {
    const vec3 v = vec3(texelFetch(Xyz, k).r, texelFetch(Xyz, n + k).r, texelFetch(Xyz, 2 * n + k).r);
    lo = min(lo, v);
    hi = max(hi, v);
  }
  bounds[2 * b] = vec4(lo, 0.0);
  bounds[2 * b + 1] = vec4(hi, 0.0);
}
