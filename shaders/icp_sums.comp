// ICP, per instance (one workgroup each): the sums of the matched pairs that a point-to-point
// fit needs, with the observed points taken relative to the current translation (the values stay
// object-sized, so float sums keep their precision): count, sum a, sum b, sum a b^T for
// a = model point (object frame), b = q - t.
#version 450

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer Points { vec4 points[]; };
layout(binding = 1) readonly buffer Offsets { int offsets[]; };
layout(binding = 2) readonly buffer Poses { float poses[]; };
layout(binding = 3) readonly buffer Model { vec4 model[]; };
layout(binding = 4) readonly buffer Match { int match[]; };
layout(binding = 5) writeonly buffer Sums { float sums[]; };  // [S, 16]

layout(push_constant) uniform Push {
  uint n;
  uint instances;
  uint per_class;
  uint model_stride;
} p;

shared float partial[gl_WorkGroupSize.x][16];

void main() {
  const uint inst = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint local = gl_WorkGroupSize.x;
  const vec3 t = vec3(poses[inst * 16 + 9], poses[inst * 16 + 10], poses[inst * 16 + 11]);
  const uint first = (inst / p.per_class) * p.model_stride;
  float acc[16];
  for (uint k = 0; k < 16; ++k) acc[k] = 0.0;
  for (uint s = uint(offsets[inst]) + lid; s < uint(offsets[inst + 1]); s += local) {
    const int m = match[s];
    if (m < 0) continue;
    const vec3 a = model[first + uint(m)].xyz;
    const vec3 b = points[s].xyz - t;
    acc[0] += 1.0;
    for (uint i = 0; i < 3; ++i) {
      acc[1 + i] += a[i];
      acc[4 + i] += b[i];
      for (uint j = 0; j < 3; ++j) acc[7 + 3 * i + j] += a[i] * b[j];
    }
  }
  for (uint k = 0; k < 16; ++k) partial[lid][k] = acc[k];
  barrier();
  for (uint width = local / 2; width > 0; width /= 2) {
    if (lid < width)
      for (uint k = 0; k < 16; ++k) partial[lid][k] += partial[lid + width][k];
    barrier();
  }
  if (lid < 16) sums[inst * 16 + lid] = partial[0][lid];
}
