// out = x > 0 ? x : w[c] * x, with c the channel (dimension 0) of x; one shared weight when
// channels == 1, as nn.PReLU() has by default.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) readonly buffer W { float w[]; };
layout(binding = 2) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push {
  uint count;
  uint inner;     // elements per channel
  uint channels;  // number of weights: 1 or the channel count
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.count) return;
  const float v = x[i];
  const float slope = w[p.channels == 1 ? 0 : (i / p.inner) % p.channels];
  o[i] = v > 0.0 ? v : slope * v;
}
