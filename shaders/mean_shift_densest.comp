// Mean-shift, one iteration of the densest seed of each problem only (MeanShiftSeeds::kDensest):
// the mode is C[i*], and i* depends on the original votes alone, so when nothing but the mode
// is wanted the other seeds need not move. The problem stops when this seed's own shift is below
// the tolerance (the official rule waits for the largest shift of all seeds: the mode moves a
// little further toward the same point meanwhile; kernels/mean_shift.h). One invocation per
// problem owns its state words, so no atomics are needed.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) uniform textureBuffer Votes;  // [B, N] xyzw
layout(binding = 1) readonly buffer Offsets { int offsets[]; };
layout(binding = 2) buffer Seeds { vec4 seeds[]; };
layout(binding = 3) buffer State { uint state[]; };

void main() {
  const uint q = flat_index();
  if (q >= p.batches * p.groups) return;
  const uint t = p.iteration;
  const uint base = q * kStateWords;
  state[base + (t + 1) % 3] = 0;
  const uint slot = state[base + kBestSlot];
  if (slot == 0xFFFFFFFFu) return;
  if (!(uintBitsToFloat(state[base + (t + 2) % 3]) >= p.tolerance)) return;
  const uint b = q / p.groups;
  const uint g = q % p.groups;
  const float k = -0.5 * 1.4426950408889634 / (p.bandwidth * p.bandwidth);
  const vec3 c = seeds[slot].xyz;
  vec4 sum = vec4(0.0);
  const int end = int(b * p.n) + offsets[g + 1];
  for (int j = int(b * p.n) + offsets[g]; j < end; ++j) {
    const vec4 a = vec4(texelFetch(Votes, j).xyz, 1.0);
    const vec3 d = c - a.xyz;
    sum += exp2(k * dot(d, d)) * a;
  }
  const vec3 next = sum.w > 0.0 ? sum.xyz / sum.w : c;
  seeds[slot].xyz = next;
  state[base + t % 3] = floatBitsToUint(length(next - c));
  state[base + kIterations] += 1;
}
