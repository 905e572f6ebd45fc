// Mean-shift mode selection, part 2, one invocation per problem: the mode is the converged seed
// of the densest original vote; w holds the problem's vote count (0: no votes, no mode).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) readonly buffer Offsets { int offsets[]; };
layout(binding = 1) readonly buffer Seeds { vec4 seeds[]; };
layout(binding = 2) writeonly buffer Modes { vec4 modes[]; };  // [B, groups]
layout(binding = 3) buffer State { uint state[]; };

void main() {
  const uint q = flat_index();
  if (q >= p.batches * p.groups) return;
  const uint b = q / p.groups;
  const uint g = q % p.groups;
  const int count = offsets[g + 1] - offsets[g];
  if (count <= 0) {
    modes[q] = vec4(0.0);
    state[q * kStateWords + kBestSlot] = 0xFFFFFFFFu;
    return;
  }
  const uint local = 0xFFFFu - (state[q * kStateWords + kBestKey] & 0xFFFFu);
  const uint slot = b * p.n + uint(offsets[g]) + local;
  state[q * kStateWords + kBestSlot] = slot;
  modes[q] = vec4(seeds[slot].xyz, float(count));
}
