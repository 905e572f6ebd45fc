// Votes in slot order: vote[b, s] = xyz[:, i] - offset[b*3 + c, i] for the point i = order[s]
// (PVN3D's offsets point from the target to the point, so the target is point - offset), as
// xyzw with w = 1; slots without a point (order -1) get zeros. Without offsets the vote is the
// point itself. The xyzw layout lets mean-shift read one vec4 per vote.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const bool HAS_OFFSETS = true;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };        // [3, N]
layout(binding = 1) readonly buffer Offsets { float offs[]; };   // [3B, N] (unused without)
layout(binding = 2) readonly buffer Order { int order[]; };      // [N]
layout(binding = 3) writeonly buffer Votes { vec4 votes[]; };    // [B, N]

layout(push_constant) uniform Push {
  uint n;
  uint batches;
} p;

void main() {
  const uint k = flat_index();
  if (k >= p.n * p.batches) return;
  const uint b = k / p.n;
  const uint s = k % p.n;
  const int i = order[s];
  if (i < 0) {
    votes[k] = vec4(0.0);
    return;
  }
  vec3 v = vec3(xyz[i], xyz[p.n + i], xyz[2 * p.n + i]);
  if (HAS_OFFSETS) {
    const uint base = 3 * b * p.n + uint(i);
    v -= vec3(offs[base], offs[base + p.n], offs[base + 2 * p.n]);
  }
  votes[k] = vec4(v, 1.0);
}
