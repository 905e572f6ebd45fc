// Shared by the mean_shift_* shaders (kernels/mean_shift.h describes the op).
//
// Votes are B batches of N slots (xyzw); the slots of group g are [offsets[g], offsets[g+1]) in
// every batch, and slot_group[s] says which group slot s belongs to (-1: none). Each (batch,
// group) pair q = b * groups + g is one independent mean-shift problem with its own state:
#ifndef PVN3D_MEAN_SHIFT_GLSL
#define PVN3D_MEAN_SHIFT_GLSL

const uint kStateWords = 8;
// words 0..2: the largest seed shift of an iteration (float bits; positive floats order like
//             uints, so atomicMax works), triple-buffered by iteration % 3: iteration t reads
//             what t-1 wrote, writes its own word and clears the one t+1 will write, which t-2
//             wrote and t-1 read. A problem stays active while the shift it read is >= the
//             tolerance; empty problems start converged.
const uint kIterations = 3;  // iterations run
const uint kBestKey = 4;     // max over seeds of (density << 16) | (0xFFFF - local slot)
const uint kBestSlot = 5;    // the densest seed's slot, or 0xFFFFFFFF for an empty problem

layout(push_constant) uniform Push {
  uint n;           // slots per batch
  uint batches;
  uint groups;
  uint iteration;   // mean_shift_step only
  float bandwidth;
  float tolerance;
} p;

// Seeds are processed in blocks of 4 consecutive slots of one batch: one fetch of a vote feeds
// four seeds (on lavapipe the fetches, not the arithmetic, bound this loop).
const uint kBlock = 4;

uint block_count() {
  return (p.n + kBlock - 1) / kBlock;
}

// Grid-stride loops: the host may launch fewer invocations than there are blocks (see
// kernels/mean_shift.cpp for how many, and why no invocation may own too many).
uint invocation_count() {
  return gl_NumWorkGroups.x * gl_NumWorkGroups.y * gl_WorkGroupSize.x;
}

// Squared distance without fused multiply-adds, so that every device and the CPU reference
// decide `d^2 < bandwidth^2` the same way for the same votes.
float distance2(vec3 a, vec3 b) {
  precise vec3 d = a - b;
  precise float r = d.x * d.x + d.y * d.y + d.z * d.z;
  return r;
}

#endif
