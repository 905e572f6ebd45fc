// Ball query with one SUBGROUP per centre (the alternative to ball_query.comp, which gives each
// invocation a centre; same semantics, same block skipping, same output, bit for bit).
//
// The subgroup tests W blocks' bounding boxes at once, W its number of member invocations, then
// scans the near blocks in order, W points per step, one per invocation, and keeps the hits in
// index order with a ballot: a hit's slot is the scale's count so far plus the number of hits on
// lower invocations. Every branch that decides the scan is subgroup-uniform, so the subgroup stops
// exactly when this centre's lists are full (not when the slowest of several centres does), and
// no invocation idles while another scans. Nothing depends on the subgroup size: W is counted and
// invocations are ranked among the members, so even a partial subgroup sees every point in order.
// Needs subgroup basic and ballot operations in compute shaders.
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint SCALES = 1;  // 1..4
layout(constant_id = 2) const uint BLOCK = 32;

layout(binding = 0) uniform textureBuffer Xyz;      // 3 x N, r32f
layout(binding = 1) uniform textureBuffer Centres;  // 3 x npoint, r32f
layout(binding = 2) uniform textureBuffer Bounds;   // blocks x 2, rgba32f
layout(binding = 3) writeonly buffer Idx { int idx[]; };  // npoint x total

layout(push_constant) uniform Push {
  uint n;
  uint npoint;
  uint total;
  uint blocks;
  vec4 radius2;
  uvec4 nsample;
  uvec4 offset;
  float reach2;
} p;

// Set bits of `m` below bit `b`: the rank of invocation `b` among the members `m`.
uint bits_below(uvec4 m, uint b) {
  uint r = 0;
  [[unroll]] for (uint w = 0; w < 4; ++w) {
    const uint lo = w * 32;
    uint word = b <= lo ? 0u : m[w];
    if (b > lo && b < lo + 32) word &= (1u << (b - lo)) - 1u;
    r += bitCount(word);
  }
  return r;
}

void main() {
  const uvec4 members = subgroupBallot(true);
  const uint width = subgroupBallotBitCount(members);
  const uint lane = subgroupBallotExclusiveBitCount(members);
  const int n = int(p.n);
  const uint stride = gl_NumWorkGroups.x * gl_NumSubgroups;
  for (uint j = gl_WorkGroupID.x * gl_NumSubgroups + gl_SubgroupID; j < p.npoint; j += stride) {
    const vec3 c = vec3(texelFetch(Centres, int(j)).r, texelFetch(Centres, int(p.npoint + j)).r,
                        texelFetch(Centres, int(2 * p.npoint + j)).r);
    const uint row = j * p.total;
    uint count[4] = uint[4](0, 0, 0, 0);
    int first[4] = int[4](0, 0, 0, 0);
    bool open = true;
    for (uint b0 = 0; b0 < p.blocks && open; b0 += width) {
      const uint mine = b0 + lane;
      bool near = false;
      if (mine < p.blocks) {
        const vec3 gap = max(max(texelFetch(Bounds, int(2 * mine)).xyz - c, vec3(0.0)),
                             c - texelFetch(Bounds, int(2 * mine + 1)).xyz);
        near = gap.x * gap.x + gap.y * gap.y + gap.z * gap.z < p.reach2;
      }
      uvec4 pending = subgroupBallot(near);
      while (open && pending != uvec4(0)) {
        const uint id = subgroupBallotFindLSB(pending);
        pending[id / 32] &= ~(1u << (id % 32));
        const int begin = int((b0 + bits_below(members, id)) * BLOCK);
        const int end = min(n, begin + int(BLOCK));
        for (int k0 = begin; k0 < end && open; k0 += int(width)) {
          const int k = k0 + int(lane);
          const bool inside = k < end;
          const int kc = inside ? k : begin;
          const float x = texelFetch(Xyz, kc).r;
          const float y = texelFetch(Xyz, n + kc).r;
          const float z = texelFetch(Xyz, 2 * n + kc).r;
          precise const float d2 =
              (c.x - x) * (c.x - x) + (c.y - y) * (c.y - y) + (c.z - z) * (c.z - z);
          open = false;
          [[unroll]] for (uint s = 0; s < SCALES; ++s) {
            if (count[s] < p.nsample[s]) {
              const bool hit = inside && d2 < p.radius2[s];
              const uvec4 hits = subgroupBallot(hit);
              const uint found = subgroupBallotBitCount(hits);
              if (found > 0) {
                // The first hit is on the lowest member with a hit: point k0 + its rank.
                if (count[s] == 0)
                  first[s] = k0 + int(bits_below(members, subgroupBallotFindLSB(hits)));
                const uint slot = count[s] + subgroupBallotExclusiveBitCount(hits);
                if (hit && slot < p.nsample[s]) idx[row + p.offset[s] + slot] = k;
                count[s] = min(p.nsample[s], count[s] + found);
              }
              open = open || count[s] < p.nsample[s];
            }
          }
        }
      }
    }
    [[unroll]] for (uint s = 0; s < SCALES; ++s) {
      for (uint i = count[s] + lane; i < p.nsample[s]; i += width)
        idx[row + p.offset[s] + i] = first[s];
    }
  }
}
