// Farthest point sampling in ONE workgroup that loops over the picks, reducing each pick with
// subgroup operations (the alternative to furthest_point_sample.comp, whose reduction is a radix-8
// tree in shared memory; same semantics, same resumption, the same output bit for bit).
//
// Semantics of the official PointNet++ CUDA kernel, with our tie rule (furthest_point_sample.comp
// says them in full): the first pick is index 0, running distances start at 1e10, points with
// x^2 + y^2 + z^2 <= 1e-3 are never updated and never picked, squared distances are float32 sums
// in x, y, z order without FMA (`precise`), the pick is the largest running distance and the
// LOWEST index among equal ones, and with no usable point at all the pick is index 0.
//
// Invocation t owns the PER points t, t + LOCAL, t + 2 LOCAL, ... in registers, as in the loop
// variant. Per pick:
//   1. each invocation's best (larger distance, then lower index; -1 and index 0 when it owns no
//      usable point);
//   2. within each subgroup, subgroupMax of the distance, then subgroupMin of the index over the
//      invocations that hold that maximum: the subgroup's best by the same rule (the order is
//      total, so the two-step reduction gives the same winner as any other order);
//   3. one elected invocation per subgroup writes it to shared slot gl_SubgroupID; ONE barrier;
//   4. every subgroup reduces the subgroups' candidates itself: each member invocation takes
//      the best of slots rank, rank + width, ... (rank and width counted among the ACTIVE members
//      with subgroupExclusiveAdd / subgroupAdd, so a partial subgroup, whose inactive lanes do
//      not run, still covers every slot), then the same two subgroup operations. Every invocation
//      ends with the same pick, so nothing is broadcast and no second barrier is needed.
// Nothing depends on the subgroup size (8 on lavapipe, 32 on NVIDIA, 64 on AMD, any power of two
// up to 128) nor on LOCAL being a multiple of it.
//
// Why one barrier per pick is race-free: the shared arrays are double-buffered by pick parity.
// Pick j writes and then reads buffer j & 1; pick j + 1 writes the other buffer; pick j + 2 writes
// buffer j & 1 again, but an invocation gets there only after the barrier of pick j + 1, which
// every invocation reaches only after its reads of pick j. Within a pick, every write to a buffer
// comes before the barrier and every read after it. (One more barrier per dispatch, before the
// first pick, orders the slots' initialisation.)
//
// Dispatch d runs picks [first, last) and continues where dispatch d-1 stopped, exactly as the
// loop variant: it reloads the running distances from Temp and the previous pick from Idx, and
// saves the distances at its end; the host splits the picks to stay within lavapipe's loop
// budget.
// Needs subgroup basic and arithmetic operations in compute shaders.
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint LOCAL = 1;  // == local_size_x, at most 4096
layout(constant_id = 2) const uint PER = 1;    // points per invocation; LOCAL * PER >= N

layout(binding = 0) uniform textureBuffer Xyz;  // 3 x N, r32f: row 0 = x, 1 = y, 2 = z
layout(binding = 1) buffer Idx { int idx[]; };                      // npoint
layout(binding = 2) writeonly buffer Centres { float centres[]; };  // 3 x npoint
layout(binding = 3) buffer Temp { float temp[]; };                  // N running distances

layout(push_constant) uniform Push {
  uint n;
  uint npoint;
  uint first;  // first pick of this dispatch (0 on the first dispatch)
  uint last;   // one past its last pick
} p;

// One slot per subgroup and parity; a workgroup never has more subgroups than invocations.
shared float s_dist[2 * LOCAL];
shared int s_index[2 * LOCAL];

const int kNoIndex = 0x7fffffff;

// The subgroup's best of the members' (v, vi): largest distance, then lowest index.
int subgroup_best_index(float v, int vi, out float best) {
  best = subgroupMax(v);
  return subgroupMin(v == best ? vi : kNoIndex);
}

void write_pick(uint j, int k) {
  idx[j] = k;
  centres[j] = texelFetch(Xyz, k).r;
  centres[p.npoint + j] = texelFetch(Xyz, int(p.n) + k).r;
  centres[2 * p.npoint + j] = texelFetch(Xyz, 2 * int(p.n) + k).r;
}

void main() {
  const uint t = gl_LocalInvocationID.x;
  const int n = int(p.n);
  // This invocation's rank among its subgroup's active members, and their number.
  const uint rank = subgroupExclusiveAdd(1u);
  const uint width = subgroupAdd(1u);

  float px[PER], py[PER], pz[PER], dist[PER];
  bool usable[PER];
  [[unroll]] for (uint i = 0; i < PER; ++i) {
    const int k = int(t + i * LOCAL);
    const bool inside = k < n;
    const int kc = inside ? k : 0;
    px[i] = texelFetch(Xyz, kc).r;
    py[i] = texelFetch(Xyz, n + kc).r;
    pz[i] = texelFetch(Xyz, 2 * n + kc).r;
    precise const float mag = px[i] * px[i] + py[i] * py[i] + pz[i] * pz[i];
    // `mag <= 1e-3` with the official double 1e-3 is `mag < float(1e-3)` for a float mag (see
    // furthest_point_sample.comp).
    usable[i] = inside && !(mag < 1e-3);
    dist[i] = p.first == 0 || !inside ? 1e10 : temp[kc];
  }

  // Every slot starts as a candidate that never wins (distance -1 loses to any usable point's,
  // index kNoIndex to index 0 at -1), so slots no subgroup writes are harmless. The final
  // reduction reads max(gl_NumSubgroups, ceil(LOCAL / gl_SubgroupSize)) slots: on Mesa 22.3's
  // lavapipe gl_NumSubgroups falls short when LOCAL is not a multiple of its 8-wide subgroups
  // (measured: bounded by it, the loop missed the partial subgroup's candidates at 12 and 36
  // invocations; Mesa 25.0 was right), and a driver that packs invocations differently may
  // have more subgroups than the ceiling.
  [[unroll]] for (uint parity = 0; parity < 2; ++parity) {
    s_dist[parity * LOCAL + t] = -1.0;
    s_index[parity * LOCAL + t] = kNoIndex;
  }
  const uint slots =
      min(LOCAL, max(gl_NumSubgroups, (LOCAL + gl_SubgroupSize - 1) / gl_SubgroupSize));
  const uint chunks = (slots + width - 1) / width;
  barrier();

  int old = 0;
  if (p.first == 0) {
    if (t == 0) write_pick(0, 0);
  } else {
    old = idx[p.first - 1];
  }

  for (uint j = max(p.first, 1u); j < p.last; ++j) {
    const float x1 = texelFetch(Xyz, old).r;
    const float y1 = texelFetch(Xyz, n + old).r;
    const float z1 = texelFetch(Xyz, 2 * n + old).r;
    float best = -1.0;
    int besti = 0;
    [[unroll]] for (uint i = 0; i < PER; ++i) {
      precise const float d =
          (px[i] - x1) * (px[i] - x1) + (py[i] - y1) * (py[i] - y1) + (pz[i] - z1) * (pz[i] - z1);
      dist[i] = usable[i] ? min(d, dist[i]) : dist[i];
      // Strict: within one invocation the earlier point, i.e. the lower index, wins a tie.
      if (usable[i] && dist[i] > best) {
        best = dist[i];
        besti = int(t + i * LOCAL);
      }
    }

    float group_best;
    const int group_besti = subgroup_best_index(best, besti, group_best);
    const uint base = (j & 1u) * LOCAL;
    if (subgroupElect()) {
      s_dist[base + gl_SubgroupID] = group_best;
      s_index[base + gl_SubgroupID] = group_besti;
    }
    barrier();

    // The subgroups' candidates, reduced by every subgroup: the index decides ties, so the
    // result does not depend on the order of the slots. The chunk loop's trip count is the same
    // for every member, so the subgroup operations after it find the whole subgroup there.
    float b = -1.0;
    int bi = kNoIndex;
    for (uint c = 0; c < chunks; ++c) {
      const uint s = c * width + rank;
      if (s < slots) {
        const float v = s_dist[base + s];
        const int vi = s_index[base + s];
        if (v > b || (v == b && vi < bi)) {
          b = v;
          bi = vi;
        }
      }
    }
    float pick_best;
    old = subgroup_best_index(b, bi, pick_best);
    if (t == 0) write_pick(j, old);
  }

  if (p.last < p.npoint) {
    [[unroll]] for (uint i = 0; i < PER; ++i) {
      const uint k = t + i * LOCAL;
      if (k < p.n) temp[k] = dist[i];
    }
  }
}
