// A stable counting sort of points by label, in one workgroup: the points of group g (label g,
// for min_label <= g < groups) occupy slots [offsets[g], offsets[g+1]) in ascending point order.
// Points with other labels are left out. Stability matters: mean-shift breaks ties between
// equally dense votes by the lowest slot, which is then the lowest point index, as in the
// reference. One workgroup because the work is O(N x local size) and tiny next to mean-shift.
#version 450

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MAX_GROUPS = 64;

layout(binding = 0) readonly buffer Labels { int labels[]; };       // [N]
layout(binding = 1) writeonly buffer Order { int order[]; };        // [N] point of each slot, -1
layout(binding = 2) writeonly buffer Offsets { int offsets[]; };    // [groups + 1]
layout(binding = 3) writeonly buffer SlotOf { int slot_of[]; };     // [N] slot of each point, -1
layout(binding = 4) writeonly buffer SlotGroup { int slot_group[]; };  // [N] group of each slot, -1

layout(push_constant) uniform Push {
  uint n;
  uint groups;
  int min_label;
} p;

shared uint counts[MAX_GROUPS];
shared uint running[MAX_GROUPS];
shared int tile[gl_WorkGroupSize.x];

int group_of(uint i) {
  if (i >= p.n) return -1;
  const int l = labels[i];
  return l >= p.min_label && l < int(p.groups) ? l : -1;
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint local = gl_WorkGroupSize.x;
  for (uint g = lid; g < p.groups; g += local) counts[g] = 0;
  barrier();
  for (uint i = lid; i < p.n; i += local) {
    const int g = group_of(i);
    if (g >= 0) atomicAdd(counts[g], 1u);
  }
  barrier();
  if (lid == 0) {
    uint sum = 0;
    for (uint g = 0; g < p.groups; ++g) {
      running[g] = sum;
      offsets[g] = int(sum);
      sum += counts[g];
    }
    offsets[p.groups] = int(sum);
    counts[0] = sum;  // the total, for the tail below; the per-group counts are no longer needed
  }
  barrier();
  const uint total = counts[0];

  for (uint base = 0; base < p.n; base += local) {
    const uint i = base + lid;
    const int g = group_of(i);
    tile[lid] = g;
    barrier();
    if (g >= 0) {
      uint rank = 0;
      for (uint j = 0; j < lid; ++j) rank += tile[j] == g ? 1u : 0u;
      const uint slot = running[g] + rank;
      order[slot] = int(i);
      slot_group[slot] = g;
      slot_of[i] = int(slot);
    } else if (i < p.n) {
      slot_of[i] = -1;
    }
    barrier();
    if (g >= 0) atomicAdd(running[g], 1u);
    barrier();
  }
  for (uint s = total + lid; s < p.n; s += local) {
    order[s] = -1;
    slot_group[s] = -1;
  }
}
