// labels[i] = argmax over classes c of logits[c, i]; ties go to the lowest class (as the first
// maximum in torch.argmax). Logits are C x N, the layout of the segmentation head.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Logits { float logits[]; };
layout(binding = 1) writeonly buffer Labels { int labels[]; };

layout(push_constant) uniform Push {
  uint n;        // points
  uint classes;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  float best = logits[i];
  int label = 0;
  for (uint c = 1; c < p.classes; ++c) {
    const float v = logits[c * p.n + i];
    if (v > best) {
      best = v;
      label = int(c);
    }
  }
  labels[i] = label;
}
