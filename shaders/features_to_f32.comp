// f16 -> f32 (kernels/convert_features.h): exact, where an fp16 plan's features end (the heads'
// outputs, before voting).
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_16bit_storage : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float16_t x[]; };
layout(binding = 1) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint count;
} p;

void main() {
  const uint i = flat_index();
  if (i < p.count) y[i] = float(x[i]);
}
