// Sampling, the 0/1 values the scans count. MODE 0: valid pixels (z > 0). MODE 1: the entries of
// the random order (a permutation of 0..P-1, drawn on the host) that name a valid rank (< M):
// the first N of them are a uniform random N-subset of the valid points.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "sample_points.glsl"
layout(constant_id = 1) const uint MODE = 0;

layout(binding = 0) readonly buffer Source { uint words[]; };  // MODE 0: xyz (f32); 1: order
layout(binding = 1) readonly buffer Info { int info[]; };
layout(binding = 2) writeonly buffer Flags { int flags[]; };

void main() {
  const uint i = flat_index();
  if (i >= p.pixels) return;
  if (MODE == 0) {
    flags[i] = uintBitsToFloat(words[2 * p.pixels + i]) > 0.0 ? 1 : 0;
  } else {
    flags[i] = int(words[i]) < info[kInfoValid] ? 1 : 0;
  }
}
