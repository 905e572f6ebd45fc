// Max over the neighbours of every group: out[c, j] = max_s x[c, j, s] for x = C x npoint x
// nsample (the last step of a PointNet++ SA scale, after its shared MLP). One invocation per
// output; `out` may be a slice of a larger tensor (the concatenation of an SA level's scales).
#version 450
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { feature_t x[]; };     // C x npoint x nsample
layout(binding = 1) writeonly buffer Out { feature_t o[]; };  // C x npoint

layout(push_constant) uniform Push {
  uint groups;  // C x npoint
  uint nsample;
} p;

void main() {
  const uint g = flat_index();
  if (g >= p.groups) return;
  const uint base = g * p.nsample;
  float m = float(x[base]);
  for (uint s = 1; s < p.nsample; ++s) m = max(m, float(x[base + s]));
  o[g] = STORE(m);
}
