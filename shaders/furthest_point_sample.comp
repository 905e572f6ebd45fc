// Farthest point sampling in ONE workgroup that loops over the picks (a pick depends on every
// point's distance to the previous pick, and barriers do not reach across workgroups).
//
// Semantics of the official PointNet++ CUDA kernel, with our tie rule:
//   - the first pick is index 0; every running distance starts at 1e10;
//   - points with x^2 + y^2 + z^2 <= 1e-3 are skipped: never updated, never picked;
//   - squared distances in float32, (x2-x1)^2 + (y2-y1)^2 + (z2-z1)^2 summed in that order and
//     never fused into FMAs (`precise`), so every device and the CPU reference agree bit for bit;
//   - the pick is the largest running distance, the LOWEST index among equal ones (the official
//     kernel's choice depends on its 512-thread layout; ours is the same on any device);
//   - with no usable point at all the pick is index 0 (the official initial value).
//
// Invocation t owns the PER points t, t + LOCAL, t + 2 LOCAL, ... and keeps their coordinates and
// running distances in registers for the whole run: the loops over PER have a constant trip count
// and are unrolled, so a pick costs no memory traffic but the reduction. (On lavapipe every
// storage-buffer or texel access is a per-lane gather; keeping the points in registers made this
// op several times faster, see bench/RESULTS.md.)
//
// Reduction of the LOCAL candidates per pick: a radix-8 tree in shared memory, one barrier per
// level (two levels for 64 invocations, four for 1024), the better of each group of 8 by larger
// distance then lower index. The shared arrays are double-buffered by pick parity, so the next
// pick's writes never race this pick's reads.
//
// Dispatch d runs picks [first, last) and continues where dispatch d-1 stopped: it reloads the
// running distances from Temp and the previous pick from Idx, and saves the distances at its end.
// The host splits the picks so that no dispatch exceeds lavapipe's budget of 65535 loop iterations
// per invocation (all loops of a shader share that budget; past it every loop silently exits).
#version 450
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require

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

const uint RADIX = 8;
// Shared slots per parity: LOCAL for level 0, then ceil(LOCAL / 8), ceil(LOCAL / 64), ... for at
// most four more levels (LOCAL <= 4096), which sum to at most LOCAL / 7 + 4.
const uint SLOTS = LOCAL + LOCAL / 7 + 4;

shared float s_dist[2 * SLOTS];
shared int s_index[2 * SLOTS];

// Is candidate (v, vi) better than (best, besti)? Larger distance, then lower index.
bool better(float v, int vi, float best, int besti) {
  return v > best || (v == best && vi < besti);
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
    // The official test is `mag <= 1e-3` with a double 1e-3. float(1e-3) lies above 1e-3, so
    // for a float mag that is exactly `mag < float(1e-3)`.
    usable[i] = inside && !(mag < 1e-3);
    dist[i] = p.first == 0 || !inside ? 1e10 : temp[kc];
  }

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

    // Radix-8 tree: level 0 holds the LOCAL candidates; each level keeps the best of 8.
    const uint base = (j & 1u) * SLOTS;
    s_dist[base + t] = best;
    s_index[base + t] = besti;
    barrier();
    uint level_in = base, count = LOCAL;
    [[unroll]] for (uint level = 0; level < 4; ++level) {
      if (count == 1) break;
      const uint level_out = level_in + count;
      const uint groups = (count + RADIX - 1) / RADIX;
      if (t < groups) {
        float b = s_dist[level_in + t * RADIX];
        int bi = s_index[level_in + t * RADIX];
        [[unroll]] for (uint r = 1; r < RADIX; ++r) {
          const uint s = t * RADIX + r;
          if (s < count && better(s_dist[level_in + s], s_index[level_in + s], b, bi)) {
            b = s_dist[level_in + s];
            bi = s_index[level_in + s];
          }
        }
        s_dist[level_out + t] = b;
        s_index[level_out + t] = bi;
      }
      barrier();
      level_in = level_out;
      count = groups;
    }
    old = s_index[level_in];
    if (t == 0) write_pick(j, old);
  }

  if (p.last < p.npoint) {
    [[unroll]] for (uint i = 0; i < PER; ++i) {
      const uint k = t + i * LOCAL;
      if (k < p.n) temp[k] = dist[i];
    }
  }
}
