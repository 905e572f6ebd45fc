// An H x W x 3 u8 image (the bytes as uploaded, four to a word, little-endian) to the C x H x W
// f32 tensor the network reads, 0-255, unnormalised (docs/pvn3d-notes.md 2), channels in the
// model's order (SWAP: the file's RGB becomes BGR, PVN3D LineMOD).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const bool SWAP = false;

layout(binding = 0) readonly buffer Bytes { uint words[]; };   // [ceil(3P / 4)]
layout(binding = 1) writeonly buffer Rgb { float rgb[]; };     // [3, P]

layout(push_constant) uniform Push {
  uint pixels;
} p;

uint byte_at(uint i) {
  return (words[i >> 2] >> (8 * (i & 3))) & 0xFFu;
}

void main() {
  const uint i = flat_index();
  if (i >= p.pixels) return;
  for (uint c = 0; c < 3; ++c) {
    const uint src = SWAP ? 2 - c : c;
    rgb[c * p.pixels + i] = float(byte_at(3 * i + src));
  }
}
