// f32 -> f16 (kernels/convert_features.h): rounds each value to the nearest half, ties to even
// (Vulkan's conversion to a 16-bit float), where an fp16 plan's features begin.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_16bit_storage : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer X { float x[]; };
layout(binding = 1) writeonly buffer Y { float16_t y[]; };

layout(push_constant) uniform Push {
  uint count;
} p;

void main() {
  const uint i = flat_index();
  if (i < p.count) y[i] = float16_t(x[i]);
}
