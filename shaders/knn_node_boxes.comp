// knn_normals, build step 4 (shaders/include/knn_grid.glsl): the bounding boxes of one level of
// the quadtree from the level below, one invocation per node, one dispatch per level.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "knn_grid.glsl"

layout(binding = 0) buffer Boxes { vec4 boxes[]; };  // [2 nodes]

layout(push_constant) uniform Push {
  uint below_base;     // first node of the level below
  uint below_columns;
  uint below_rows;
  uint base;           // first node of this level
  uint columns;
  uint nodes;          // of this level
} p;

void main() {
  const uint n = flat_index();
  if (n >= p.nodes) return;
  const uint x = n % p.columns, y = n / p.columns;
  vec3 lo = vec3(kInf), hi = vec3(-kInf);
  [[unroll]] for (uint c = 0; c < 4; ++c) {
    const uint cx = 2 * x + (c & 1u), cy = 2 * y + (c >> 1);
    if (cx < p.below_columns && cy < p.below_rows) {
      const uint child = p.below_base + cy * p.below_columns + cx;
      lo = min(lo, boxes[2 * child].xyz);
      hi = max(hi, boxes[2 * child + 1].xyz);
    }
  }
  boxes[2 * (p.base + n)] = vec4(lo, 0.0);
  boxes[2 * (p.base + n) + 1] = vec4(hi, 0.0);
}
