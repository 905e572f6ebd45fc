// Mean-shift mode selection, part 1: the density of every original vote (the votes of its own
// problem within the bandwidth, itself included) and, per problem, the densest one; ties go to
// the lowest slot. Densities and slots are packed into one word for atomicMax (N <= 65535).
// Blocks of 4 slots as in mean_shift_step.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) uniform textureBuffer Votes;  // [B, N] xyzw
layout(binding = 1) readonly buffer Offsets { int offsets[]; };
layout(binding = 2) readonly buffer SlotGroup { int slot_group[]; };
layout(binding = 3) writeonly buffer Density { int density[]; };
layout(binding = 4) buffer State { uint state[]; };

void main() {
  const float bw2 = p.bandwidth * p.bandwidth;
  const uint blocks = block_count();
  const uint stride = invocation_count();
  for (uint blk = flat_index(); blk < blocks * p.batches; blk += stride) {
    const uint b = blk / blocks;
    const uint s0 = (blk % blocks) * kBlock;
    int g[kBlock];
    uint pending = 0;
    for (uint i = 0; i < kBlock; ++i) {
      g[i] = s0 + i < p.n ? slot_group[s0 + i] : -1;
      if (g[i] >= 0) pending |= 1u << i;
      else if (s0 + i < p.n) density[b * p.n + s0 + i] = 0;
    }
    while (pending != 0) {
      const int group = g[findLSB(pending)];
      uint mask = 0;
      for (uint i = 0; i < kBlock; ++i)
        if ((pending & (1u << i)) != 0 && g[i] == group) mask |= 1u << i;
      pending &= ~mask;
      const int base = int(b * p.n + s0);
      const int last = int(b * p.n + p.n) - 1;
      vec3 a[kBlock];
      uint count[kBlock];
      for (uint i = 0; i < kBlock; ++i) {
        a[i] = texelFetch(Votes, min(base + int(i), last)).xyz;
        count[i] = 0;
      }
      const int begin = int(b * p.n) + offsets[group];
      const int end = int(b * p.n) + offsets[group + 1];
      for (int j = begin; j < end; ++j) {
        const vec3 v = texelFetch(Votes, j).xyz;
        for (uint i = 0; i < kBlock; ++i) count[i] += distance2(a[i], v) < bw2 ? 1u : 0u;
      }
      const uint q = b * p.groups + uint(group);
      for (uint i = 0; i < kBlock; ++i) {
        if ((mask & (1u << i)) == 0) continue;
        density[base + i] = int(count[i]);
        const uint local = uint(base + i - begin);
        atomicMax(state[q * kStateWords + kBestKey], (count[i] << 16) | (0xFFFFu - local));
      }
    }
  }
}
