// Keeps a point's label only where the point's slot is a mean-shift inlier (PVN3D's centre
// clustering filter: the keypoint votes of the centre inliers only); -1 elsewhere.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Labels { int labels[]; };    // [N]
layout(binding = 1) readonly buffer SlotOf { int slot_of[]; };   // [N]
layout(binding = 2) readonly buffer Inliers { int inliers[]; };  // [N] per slot
layout(binding = 3) writeonly buffer Out { int kept[]; };        // [N]

layout(push_constant) uniform Push {
  uint n;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  const int s = slot_of[i];
  kept[i] = labels[i] >= 0 && s >= 0 && inliers[s] != 0 ? labels[i] : -1;
}
