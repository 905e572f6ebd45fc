// Instances from the converged centre seeds of each class, one workgroup per class. Round after
// round, the densest seed not yet taken (by its ORIGINAL vote's density, lowest slot on ties,
// the same choice as mean-shift's mode) names a mode; every untaken seed that converged within
// the bandwidth of it merges into it. A mode that gathered at least `min_votes` seeds becomes
// the class's next instance, up to `per_class`. With per_class = 1 and min_votes = 1 this is
// PVN3D's one instance per class: the first round's mode is mean-shift's mode.
//
// Instance m of class g is row g * per_class + m of the table:
//   [x, y, z, seeds merged (0: no instance), class, density of its seed, its slot, 0]
#version 450

layout(local_size_x_id = 0) in;

layout(binding = 0) readonly buffer Seeds { vec4 seeds[]; };      // [N] converged, slot order
layout(binding = 1) readonly buffer Density { int density[]; };   // [N]
layout(binding = 2) readonly buffer Offsets { int offsets[]; };   // [classes + 1]
layout(binding = 3) buffer Taken { int taken[]; };                // [N] scratch
layout(binding = 4) writeonly buffer Table { float table[]; };    // [classes * per_class, 8]

layout(push_constant) uniform Push {
  uint n;
  uint classes;
  uint per_class;
  uint min_votes;
  uint rounds;
  float bandwidth;
} p;

shared uint best;
shared uint merged;
shared uint accepted;

float distance2(vec3 a, vec3 b) {
  precise vec3 d = a - b;
  precise float r = d.x * d.x + d.y * d.y + d.z * d.z;
  return r;
}

void main() {
  const uint g = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint local = gl_WorkGroupSize.x;
  const uint begin = uint(offsets[g]);
  const uint end = uint(offsets[g + 1]);
  const float bw2 = p.bandwidth * p.bandwidth;
  // Each invocation owns the same slots in every round, so `taken` needs no cross-invocation
  // synchronisation.
  for (uint s = begin + lid; s < end; s += local) taken[s] = 0;
  // lid 0 writes every row of this class, so it also clears them: no ordering between
  // invocations' buffer writes is needed.
  if (lid == 0) {
    for (uint r = 0; r < p.per_class * 8; ++r) table[g * p.per_class * 8 + r] = 0.0;
    accepted = 0;
  }

  for (uint round = 0; round < p.rounds; ++round) {
    if (lid == 0) {
      best = 0;
      merged = 0;
    }
    barrier();
    for (uint s = begin + lid; s < end; s += local)
      if (taken[s] == 0) atomicMax(best, (uint(density[s]) << 16) | (0xFFFFu - (s - begin)));
    barrier();
    // Every untaken seed has density >= 1 (it counts itself), so best == 0 means none is left.
    if (best == 0) break;
    const uint star = begin + 0xFFFFu - (best & 0xFFFFu);
    const vec3 c = seeds[star].xyz;
    for (uint s = begin + lid; s < end; s += local) {
      if (taken[s] == 0 && distance2(seeds[s].xyz, c) < bw2) {
        taken[s] = int(round) + 1;
        atomicAdd(merged, 1u);
      }
    }
    barrier();
    if (lid == 0 && merged >= p.min_votes && accepted < p.per_class) {
      const uint row = (g * p.per_class + accepted) * 8;
      table[row + 0] = c.x;
      table[row + 1] = c.y;
      table[row + 2] = c.z;
      table[row + 3] = float(merged);
      table[row + 4] = float(g);
      table[row + 5] = float(density[star]);
      table[row + 6] = float(star);
      accepted += 1;
    }
    barrier();
    if (accepted >= p.per_class) break;
  }
}
