// Mean-shift, one iteration per dispatch (push constant `iteration`); the host records the
// maximum number of these. C_i <- sum_j w_ij A_j / sum_j w_ij, w_ij = exp(-0.5 |C_i - A_j|^2 /
// bw^2), over the votes A of the seed's own problem. Seeds are independent of each other; only
// the stopping rule (the largest shift of the problem) couples them. Once a problem has converged
// its seeds skip the work, so the dispatches after convergence cost a few state reads each.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) uniform textureBuffer Votes;  // [B, N] xyzw
layout(binding = 1) readonly buffer Offsets { int offsets[]; };
layout(binding = 2) readonly buffer SlotGroup { int slot_group[]; };
layout(binding = 3) buffer Seeds { vec4 seeds[]; };
layout(binding = 4) buffer State { uint state[]; };

void main() {
  const uint t = p.iteration;
  const uint read_word = (t + 2) % 3;
  const uint write_word = t % 3;
  const uint clear_word = (t + 1) % 3;
  const uint first = flat_index();
  const uint stride = invocation_count();
  for (uint q = first; q < p.batches * p.groups; q += stride)
    state[q * kStateWords + clear_word] = 0;

  // exp(x) = exp2(x * log2(e)): fold log2(e) into the constant.
  const float k = -0.5 * 1.4426950408889634 / (p.bandwidth * p.bandwidth);
  const uint blocks = block_count();
  for (uint blk = first; blk < blocks * p.batches; blk += stride) {
    const uint b = blk / blocks;
    const uint s0 = (blk % blocks) * kBlock;
    int g[kBlock];
    uint pending = 0;  // bit i: slot s0 + i is an active seed
    for (uint i = 0; i < kBlock; ++i) {
      g[i] = s0 + i < p.n ? slot_group[s0 + i] : -1;
      if (g[i] < 0) continue;
      const uint q = b * p.groups + uint(g[i]);
      if (uintBitsToFloat(state[q * kStateWords + read_word]) >= p.tolerance) pending |= 1u << i;
    }
    // The slots of a block nearly always share one problem; a block on a boundary takes one pass
    // per problem.
    while (pending != 0) {
      const int group = g[findLSB(pending)];
      uint mask = 0;
      for (uint i = 0; i < kBlock; ++i)
        if ((pending & (1u << i)) != 0 && g[i] == group) mask |= 1u << i;
      pending &= ~mask;
      const uint base = b * p.n + s0;
      const uint last = b * p.n + p.n - 1;
      vec3 c[kBlock];
      vec4 sums[kBlock];  // xyz: sum w A, w: sum w
      for (uint i = 0; i < kBlock; ++i) {
        c[i] = seeds[min(base + i, last)].xyz;
        sums[i] = vec4(0.0);
      }
      const int end = int(b * p.n) + offsets[group + 1];
      for (int j = int(b * p.n) + offsets[group]; j < end; ++j) {
        const vec4 a = vec4(texelFetch(Votes, j).xyz, 1.0);
        for (uint i = 0; i < kBlock; ++i) {
          const vec3 d = c[i] - a.xyz;
          sums[i] += exp2(k * dot(d, d)) * a;
        }
      }
      float shift = 0.0;
      for (uint i = 0; i < kBlock; ++i) {
        if ((mask & (1u << i)) == 0) continue;
        // The weight sum only underflows for a seed ~13 bandwidths from every vote of its
        // problem, which a weighted mean of those votes cannot reach.
        const vec3 next = sums[i].w > 0.0 ? sums[i].xyz / sums[i].w : c[i];
        seeds[base + i].xyz = next;
        shift = max(shift, length(next - c[i]));
        if (s0 + i == uint(offsets[group])) {
          atomicAdd(state[(b * p.groups + uint(group)) * kStateWords + kIterations], 1u);
        }
      }
      atomicMax(state[(b * p.groups + uint(group)) * kStateWords + write_word],
                floatBitsToUint(shift));
    }
  }
}
