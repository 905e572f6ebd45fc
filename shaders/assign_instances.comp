// Assigns every foreground point to an instance by its centre vote (point - centre offset).
// With REFINE (YCB mask refinement, docs/pvn3d-notes.md 6.2): the nearest instance of any class
// takes the point when the vote lies within 0.8 x that class's radius, which may change the
// point's class; otherwise, and always without REFINE, the point goes to the nearest instance of
// its own class. -1: background, or a class without instances.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const bool REFINE = true;

layout(binding = 0) readonly buffer Labels { int labels[]; };        // [N] argmax classes
layout(binding = 1) readonly buffer Xyz { float xyz[]; };            // [3, N]
layout(binding = 2) readonly buffer CtrOf { float ctr_of[]; };       // [3, N]
layout(binding = 3) readonly buffer Table { float table[]; };        // [instances, 8]
layout(binding = 4) readonly buffer Radii { float radii[]; };        // [classes]
layout(binding = 5) writeonly buffer Assigned { int assigned[]; };   // [N]

layout(push_constant) uniform Push {
  uint n;
  uint classes;
  uint per_class;
} p;

float distance2(vec3 a, vec3 b) {
  precise vec3 d = a - b;
  precise float r = d.x * d.x + d.y * d.y + d.z * d.z;
  return r;
}

void main() {
  const uint i = flat_index();
  if (i >= p.n) return;
  const int label = labels[i];
  if (label < 1 || label >= int(p.classes)) {
    assigned[i] = -1;
    return;
  }
  const vec3 v = vec3(xyz[i] - ctr_of[i], xyz[p.n + i] - ctr_of[p.n + i],
                      xyz[2 * p.n + i] - ctr_of[2 * p.n + i]);
  float nearest = 1.0 / 0.0;
  float own = 1.0 / 0.0;
  int nearest_m = -1;
  int own_m = -1;
  const uint count = p.classes * p.per_class;
  for (uint m = 0; m < count; ++m) {
    if (table[m * 8 + 3] <= 0.0) continue;
    const float d2 = distance2(v, vec3(table[m * 8], table[m * 8 + 1], table[m * 8 + 2]));
    if (d2 < nearest) {
      nearest = d2;
      nearest_m = int(m);
    }
    if (m / p.per_class == uint(label) && d2 < own) {
      own = d2;
      own_m = int(m);
    }
  }
  int result = own_m;
  if (REFINE && nearest_m >= 0) {
    const float r = 0.8 * radii[uint(nearest_m) / p.per_class];
    if (nearest < r * r) result = nearest_m;
  }
  assigned[i] = result;
}
