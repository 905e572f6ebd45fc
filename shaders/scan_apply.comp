// Exclusive prefix sum, pass 3 of 3: each block scans its values again and adds its offset.
#version 450

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer In { int values[]; };
layout(binding = 1) readonly buffer Sums { int sums[]; };
layout(binding = 2) writeonly buffer Out { int scanned[]; };

layout(push_constant) uniform Push {
  uint n;
} p;

shared int partial[2][gl_WorkGroupSize.x];

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint local = gl_WorkGroupSize.x;
  const uint base = gl_WorkGroupID.x * 4 * local + 4 * lid;
  int v[4];
  int s = 0;
  for (uint k = 0; k < 4; ++k) {
    v[k] = base + k < p.n ? values[base + k] : 0;
    s += v[k];
  }
  // Inclusive Hillis-Steele scan of the per-invocation sums, double-buffered.
  uint src = 0;
  partial[0][lid] = s;
  barrier();
  for (uint offset = 1; offset < local; offset *= 2) {
    const int add = lid >= offset ? partial[src][lid - offset] : 0;
    partial[1 - src][lid] = partial[src][lid] + add;
    src = 1 - src;
    barrier();
  }
  int running = sums[gl_WorkGroupID.x] + partial[src][lid] - s;
  for (uint k = 0; k < 4; ++k) {
    if (base + k < p.n) scanned[base + k] = running;
    running += v[k];
  }
}
