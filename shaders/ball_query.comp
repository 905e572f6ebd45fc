// Ball query for up to four radii at once: for each centre, the first nsample_s points in index
// order with squared distance < r_s^2, for every scale s, from one scan of the cloud (the scales
// of one SA level share their centres).
//
// Semantics of the official PointNet++ CUDA kernel: r^2 is computed in float32 by the host; the
// squared distance (cx-x)^2 + (cy-y)^2 + (cz-z)^2 is summed in that order and never fused
// (`precise`); the test is strict; slots after the last hit repeat the first hit; with no hit at
// all (impossible when the centre is a point of the cloud) the row stays 0, as the official output
// is created with torch.zeros.
//
// The scan visits blocks of BLOCK consecutive points in order and skips a block whose bounding
// box (ball_query_bounds.comp) is farther than the largest radius. The skip test is conservative:
// a point inside the box that passes d^2 < r^2 in float has a float box distance below r^2 times
// (1 + 1e-6), and the host's reach2 is r^2 times (1 + 1e-5); so the result is exactly that of the
// full scan. Points in raster order make a block a thin strip of the image, so most are skipped.
//
// One invocation per centre (ball_query_subgroup.comp gives each centre a subgroup). Output row
// j holds the scales one after another: idx[j * total + offset_s + i], i < nsample_s. Points go
// 4 per loop iteration: lavapipe ends every loop of a shader once 65535 iterations have run in
// one invocation, and this keeps clouds of up to ~60k points inside that.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint SCALES = 1;  // 1..4
layout(constant_id = 2) const uint BLOCK = 32;  // a multiple of 4
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Xyz;      // 3 x N, r32f
layout(binding = 1) uniform textureBuffer Centres;  // 3 x npoint, r32f
layout(binding = 2) uniform textureBuffer Bounds;   // blocks x 2, rgba32f
layout(binding = 3) writeonly buffer Idx { int idx[]; };  // npoint x total

layout(push_constant) uniform Push {
  uint n;
  uint npoint;
  uint total;   // sum of nsample over the scales
  uint blocks;  // ceil(n / BLOCK)
  vec4 radius2;  // per scale, float32 r * r
  uvec4 nsample;
  uvec4 offset;  // first column of each scale in a row
  float reach2;  // largest r^2 times (1 + 1e-5): the block skip test
} p;

void main() {
  const uint j = flat_index();
  if (j >= p.npoint) return;
  const vec3 c = vec3(texelFetch(Centres, int(j)).r, texelFetch(Centres, int(p.npoint + j)).r,
                      texelFetch(Centres, int(2 * p.npoint + j)).r);
  const int n = int(p.n);
  const uint row = j * p.total;

  uint count[4] = uint[4](0, 0, 0, 0);
  int first[4] = int[4](0, 0, 0, 0);
  uint open_scales = SCALES;
  for (uint b = 0; b < p.blocks && open_scales > 0; ++b) {
    const vec3 gap = max(max(texelFetch(Bounds, int(2 * b)).xyz - c, vec3(0.0)),
                         c - texelFetch(Bounds, int(2 * b + 1)).xyz);
    if (!(gap.x * gap.x + gap.y * gap.y + gap.z * gap.z < p.reach2)) continue;
    const int end = min(n, int((b + 1) * BLOCK));
    for (int k0 = int(b * BLOCK); k0 < end && open_scales > 0; k0 += 4) {
      [[unroll]] for (int u = 0; u < 4; ++u) {
        const int k = k0 + u;
        if (k >= end) break;
        const float x = texelFetch(Xyz, k).r;
        const float y = texelFetch(Xyz, n + k).r;
        const float z = texelFetch(Xyz, 2 * n + k).r;
        precise const float d2 =
            (c.x - x) * (c.x - x) + (c.y - y) * (c.y - y) + (c.z - z) * (c.z - z);
        [[unroll]] for (uint s = 0; s < SCALES; ++s) {
          if (count[s] < p.nsample[s] && d2 < p.radius2[s]) {
            if (count[s] == 0) first[s] = k;
            idx[row + p.offset[s] + count[s]] = k;
            ++count[s];
            if (count[s] == p.nsample[s]) --open_scales;
          }
        }
      }
    }
  }
  [[unroll]] for (uint s = 0; s < SCALES; ++s) {
    for (uint i = count[s]; i < p.nsample[s]; ++i) idx[row + p.offset[s] + i] = first[s];
  }
}
