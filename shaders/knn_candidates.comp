// knn_normals, sampled cloud: the query points as one xyzw texel each (w: the pixel index's bits,
// -1 without depth), so that the brute-force scan reads one texel per candidate instead of three
// scattered storage-buffer values.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Xyz { float xyz[]; };        // [3, H, W]
layout(binding = 1) readonly buffer Queries { int queries[]; };  // [Q]
layout(binding = 2) writeonly buffer Cands { vec4 cands[]; };    // [Q]

layout(push_constant) uniform Push {
  uint pixels;
  uint queries;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.queries) return;
  const int q = queries[i];
  const vec3 pt = vec3(xyz[q], xyz[p.pixels + q], xyz[2 * p.pixels + q]);
  cands[i] = pt.z > 0.0 ? vec4(pt, intBitsToFloat(q)) : vec4(0.0, 0.0, 0.0, intBitsToFloat(-1));
}
