// ICP, correspondences: every observed point of an instance, taken into the object frame by the
// instance's current pose (p = R^T (q - t)), finds its nearest model point by brute force. Pairs
// farther apart than the pose's max distance are dropped (-1).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Points { vec4 points[]; };     // [N] observed, slot order
layout(binding = 1) readonly buffer Offsets { int offsets[]; };    // [S + 1]
layout(binding = 2) readonly buffer Poses { float poses[]; };      // [S, 16]
layout(binding = 3) readonly buffer Model { vec4 model[]; };       // [classes, M] object frame
layout(binding = 4) readonly buffer Counts { int counts[]; };      // [classes]
layout(binding = 5) writeonly buffer Match { int match[]; };       // [N]

layout(push_constant) uniform Push {
  uint n;
  uint instances;
  uint per_class;
  uint model_stride;  // M
} p;

void main() {
  const uint s = flat_index();
  if (s >= p.n) return;
  match[s] = -1;
  if (s >= uint(offsets[p.instances])) return;
  // The instance owning slot s: the last one whose first slot is <= s.
  uint lo = 0, hi = p.instances;
  while (hi - lo > 1) {
    const uint mid = (lo + hi) / 2;
    if (uint(offsets[mid]) <= s) lo = mid; else hi = mid;
  }
  const uint base = lo * 16;
  if (poses[base + 13] == 0.0) return;  // not refined
  const mat3 r = mat3(poses[base + 0], poses[base + 3], poses[base + 6],   // column 0
                      poses[base + 1], poses[base + 4], poses[base + 7],   // column 1
                      poses[base + 2], poses[base + 5], poses[base + 8]);  // column 2
  const vec3 t = vec3(poses[base + 9], poses[base + 10], poses[base + 11]);
  const float limit = poses[base + 12] * poses[base + 12];
  const vec3 q = transpose(r) * (points[s].xyz - t);
  const uint cls = lo / p.per_class;
  float best = limit;
  int best_m = -1;
  const uint first = cls * p.model_stride;
  for (int m = 0; m < counts[cls]; ++m) {
    const vec3 d = model[first + uint(m)].xyz - q;
    const float d2 = dot(d, d);
    if (d2 < best) {
      best = d2;
      best_m = m;
    }
  }
  match[s] = best_m;
}
