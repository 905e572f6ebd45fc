// out = max(x, 0)
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push { uint count; } p;

void main() {
  const uint i = flat_index();
  if (i >= p.count) return;
  o[i] = max(x[i], 0.0);
}
