// Mean-shift, first dispatch: every vote is a seed (C = A), and every problem's state is reset.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) readonly buffer Votes { vec4 votes[]; };
layout(binding = 1) readonly buffer Offsets { int offsets[]; };
layout(binding = 2) writeonly buffer Seeds { vec4 seeds[]; };
layout(binding = 3) writeonly buffer State { uint state[]; };

void main() {
  const uint k = flat_index();
  if (k < p.n * p.batches) seeds[k] = votes[k];
  if (k < p.batches * p.groups) {
    const uint g = k % p.groups;
    const bool empty = offsets[g + 1] <= offsets[g];
    const uint base = k * kStateWords;
    state[base + 0] = 0;
    state[base + 1] = 0;
    // Iteration 0 reads word 2: "infinitely far from converged" unless there is nothing to do.
    state[base + 2] = empty ? 0u : floatBitsToUint(1.0 / 0.0);
    state[base + kIterations] = 0;
    state[base + kBestKey] = 0;
    state[base + kBestSlot] = 0xFFFFFFFFu;
    state[base + 6] = 0;
    state[base + 7] = 0;
  }
}
