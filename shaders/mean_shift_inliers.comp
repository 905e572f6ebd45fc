// Mean-shift labels: a vote is an inlier of its problem when it lies within the bandwidth of the
// densest ORIGINAL vote (not of the mode), as PVN3D's MeanShiftTorch returns them.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "mean_shift.glsl"

layout(binding = 0) readonly buffer Votes { vec4 votes[]; };
layout(binding = 1) readonly buffer SlotGroup { int slot_group[]; };
layout(binding = 2) readonly buffer State { uint state[]; };
layout(binding = 3) writeonly buffer Inliers { int inliers[]; };

void main() {
  const float bw2 = p.bandwidth * p.bandwidth;
  const uint stride = invocation_count();
  for (uint slot = flat_index(); slot < p.n * p.batches; slot += stride) {
    const int g = slot_group[slot % p.n];
    int inlier = 0;
    if (g >= 0) {
      const uint q = (slot / p.n) * p.groups + uint(g);
      const uint best = state[q * kStateWords + kBestSlot];
      inlier = distance2(votes[slot].xyz, votes[best].xyz) < bw2 ? 1 : 0;
    }
    inliers[slot] = inlier;
  }
}
