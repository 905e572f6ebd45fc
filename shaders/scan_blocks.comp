// Exclusive prefix sum, pass 1 of 3 (kernels/scan.h): the sum of each block of 4 x local size
// values.
#version 450

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer In { int values[]; };
layout(binding = 1) writeonly buffer Sums { int sums[]; };  // [blocks + 1]

layout(push_constant) uniform Push {
  uint n;
} p;

shared int partial[gl_WorkGroupSize.x];

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint local = gl_WorkGroupSize.x;
  const uint base = gl_WorkGroupID.x * 4 * local + 4 * lid;
  int s = 0;
  for (uint k = 0; k < 4; ++k) s += base + k < p.n ? values[base + k] : 0;
  partial[lid] = s;
  barrier();
  for (uint width = local / 2; width > 0; width /= 2) {
    if (lid < width) partial[lid] += partial[lid + width];
    barrier();
  }
  if (lid == 0) sums[gl_WorkGroupID.x] = partial[0];
}
