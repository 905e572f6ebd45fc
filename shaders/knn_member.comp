// knn_normals, sampled cloud: how often each pixel is a query (wrap-padding samples pixels more
// than once, and every copy is a point of the cloud, as PCL's k-d tree sees it). MODE 0 clears
// the counts (one invocation per pixel), MODE 1 adds every valid query (one per query).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const int MODE = 0;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };        // [3, H, W]
layout(binding = 1) readonly buffer Queries { int queries[]; };  // [Q]
layout(binding = 2) buffer Member { int member[]; };             // [H, W]

layout(push_constant) uniform Push {
  uint pixels;
  uint queries;
} p;

void main() {
  const uint i = flat_index();
  if (MODE == 0) {
    if (i < p.pixels) member[i] = 0;
  } else if (i < p.queries) {
    const int q = queries[i];
    if (xyz[2 * p.pixels + uint(q)] > 0.0) atomicAdd(member[q], 1);
  }
}
