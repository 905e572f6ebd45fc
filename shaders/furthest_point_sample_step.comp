// Farthest point sampling as one dispatch per pick (the alternative to furthest_point_sample.comp,
// which loops inside one workgroup): the points are spread over GROUPS workgroups, and the
// dependency from one pick to the next crosses workgroups through the dispatch boundary.
//
// Dispatch j (1 <= j <= npoint) first resolves pick j-1: index 0 for j = 1, otherwise the best of
// the GROUPS candidates that dispatch j-1 wrote (largest distance, lowest index among equal ones:
// the same rule as furthest_point_sample.comp, so both give identical indices). Workgroup 0
// records that pick. For j < npoint every workgroup then folds pick j-1 into its points' running
// minimum distances (1e10 before the first update, skipped points untouched, float32 sums x, y, z
// in that order and never fused) and writes its own candidate for pick j. Candidates alternate
// between two halves of the scratch by the parity of j, so a dispatch never reads what it writes.
//
// Scratch layout (u32): [0, N) the running distances as float bits; then 2 x GROUPS x 2 words of
// candidates (distance bits, index).
#version 450
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint LOCAL = 1;  // == local_size_x; sizes the shared arrays

layout(binding = 0) uniform textureBuffer Xyz;  // 3 x N, r32f
layout(binding = 1) writeonly buffer Idx { int idx[]; };            // npoint
layout(binding = 2) writeonly buffer Centres { float centres[]; };  // 3 x npoint
layout(binding = 3) buffer Scratch { uint scratch[]; };

layout(push_constant) uniform Push {
  uint n;
  uint npoint;
  uint groups;
  uint j;
} p;

shared float s_dist[LOCAL];
shared int s_index[LOCAL];

void main() {
  const uint t = gl_LocalInvocationID.x;
  const uint g = gl_WorkGroupID.x;
  const int n = int(p.n);
  const uint cand_base = p.n;

  int old = 0;
  if (p.j > 1) {
    const uint half_base = cand_base + ((p.j - 1) & 1u) * p.groups * 2;
    float best = uintBitsToFloat(scratch[half_base]);
    old = int(scratch[half_base + 1]);
    for (uint i = 1; i < p.groups; ++i) {
      const float v = uintBitsToFloat(scratch[half_base + 2 * i]);
      const int vi = int(scratch[half_base + 2 * i + 1]);
      if (v > best || (v == best && vi < old)) {
        best = v;
        old = vi;
      }
    }
  }
  if (g == 0 && t == 0) {
    idx[p.j - 1] = old;
    centres[p.j - 1] = texelFetch(Xyz, old).r;
    centres[p.npoint + p.j - 1] = texelFetch(Xyz, n + old).r;
    centres[2 * p.npoint + p.j - 1] = texelFetch(Xyz, 2 * n + old).r;
  }
  if (p.j == p.npoint) return;

  const float x1 = texelFetch(Xyz, old).r;
  const float y1 = texelFetch(Xyz, n + old).r;
  const float z1 = texelFetch(Xyz, 2 * n + old).r;
  const int stride = int(p.groups * LOCAL);
  float best = -1.0;
  int besti = 0;
  for (int k = int(g * LOCAL + t); k < n; k += stride) {
    const float x2 = texelFetch(Xyz, k).r;
    const float y2 = texelFetch(Xyz, n + k).r;
    const float z2 = texelFetch(Xyz, 2 * n + k).r;
    precise const float mag = x2 * x2 + y2 * y2 + z2 * z2;
    if (mag < 1e-3) continue;  // == the official `mag <= 1e-3` with a double 1e-3
    precise const float d = (x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1) + (z2 - z1) * (z2 - z1);
    const float prev = p.j == 1 ? 1e10 : uintBitsToFloat(scratch[k]);
    const float d2 = min(d, prev);
    scratch[k] = floatBitsToUint(d2);
    if (d2 > best) {
      best = d2;
      besti = k;
    }
  }
  s_dist[t] = best;
  s_index[t] = besti;
  barrier();
  if (t != 0) return;
  for (uint i = 1; i < LOCAL; ++i) {
    const float v = s_dist[i];
    const int vi = s_index[i];
    if (v > best || (v == best && vi < besti)) {
      best = v;
      besti = vi;
    }
  }
  const uint out_base = cand_base + (p.j & 1u) * p.groups * 2 + 2 * g;
  scratch[out_base] = floatBitsToUint(best);
  scratch[out_base + 1] = uint(besti);
}
