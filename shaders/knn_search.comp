// knn_normals, the neighbour search: the K nearest points of the cloud to every query pixel
// (kernels/knn_normals.h), the query itself included, by (distance^2, pixel), as a brute force
// ranks them; knn_normals.comp turns them into normals.
//
// One invocation per query. The neighbours are the points of the cloud's spatial structure
// (shaders/include/knn_grid.glsl: leaves of image tiles, a quadtree of bounding boxes above them),
// found by a depth-first walk of the quadtree that starts at the query's own leaf and goes on to
// the siblings of it and of each of its ancestors, visiting children nearest (on each image axis)
// to the query first, and skips every node whose box is farther than the K-th nearest point found
// so far. The walk keeps a max-heap of the K best
// (distance^2, pixel) pairs, filled at the start with K sentinels worse than any point. The skip
// test is exact: |p - q|^2 of a point in a box, summed in the same order without fusing
// (`precise`), is never below the box's, float rounding being monotonic; a box exactly at the
// K-th distance is visited (a tie may still enter by its lower pixel index). So the result is the
// brute force's, ties included (the CPU reference).
//
// The walk is resumable: a dispatch runs at most `budget` iterations of the walk's loop, saves the
// heap and the walk position in `state` when it has not finished, and the next dispatch (pass + 1)
// goes on from there. On lavapipe of Mesa 22.3 a SIMD group may run 65535 loop iterations in all
// (docs/developing.md, "The loop budget"); every iteration below costs the group at most
// 1 + (ENTRIES + 1) (floor(log2 K) + 2) of them whatever its lanes do, and the host sizes `budget`
// and the number of passes from that and from the longest walk the structure allows
// (kernels/knn_normals.cpp), so every search finishes, exactly, within the passes recorded. Elsewhere one pass with an unbounded budget does it all. (The PCA is a
// dispatch of its own: every pass runs all of a shader's code for the groups whose queries are
// done, masked, and the unrolled eigen-solver made such a pass 10x dearer.)
//
// state, in words: [Q] flags (0 searching, 1 found, 2 no depth: a zero normal), [Q, K] the
// neighbours' pixels (kNoPixel: none, in clouds of fewer than K points), then per query the
// walk's position (kResumeHeader words) and the heap's K distances (float bits).
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "knn_grid.glsl"
layout(constant_id = 3) const int ENTRIES = 4;  // offered per walk iteration
layout(constant_id = 1) const int K = 50;
layout(constant_id = 2) const int TILE_SHIFT = 2;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };          // [3, H, W]
layout(binding = 1) readonly buffer Queries { int queries[]; };    // [Q] pixels
layout(binding = 2) uniform textureBuffer Entries;                 // [entries] xyzw
layout(binding = 3) uniform textureBuffer Boxes;                   // [2 nodes] xyzw
layout(binding = 4) buffer Stats { int stats[]; };                 // [4]
layout(binding = 5) buffer State { int state[]; };                 // see above

const int kMaxLevels = 15;
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint queries;
  int leaves_x;
  int leaves_y;
  int top;      // the top level (one node)
  int budget;   // loop iterations per pass
  uint pass;
  uint last;    // 1 on the last pass
  int base[kMaxLevels];  // first node of each level
} p;

const int kResumeHeader = 4;  // walk position, entry cursor and end, iterations so far
// Walk phases (the top bits of the position word).
const int kTest = 0;     // test the node, descend or go on
const int kScan = 1;     // offer the leaf's entries [cursor, end), 4 per iteration
const int kAdvance = 2;  // on to the next sibling, or up a level
const int kDone = 3;
const int kNoPixel = 0x7FFFFFFF;  // the sentinels' pixel

float heap_d[K];
int heap_q[K];

bool worse(float da, int qa, float db, int qb) {
  return da > db || (da == db && qa > qb);
}
// Replaces the worst of the K by (d, q) when (d, q) is better, then sifts it down. Its loop runs
// at most floor(log2 K) + 1 times.
void offer(float d, int q) {
  if (!worse(heap_d[0], heap_q[0], d, q)) return;
  int i = 0;
  while (true) {
    const int l = 2 * i + 1;
    if (l >= K) break;
    int c = l;
    if (l + 1 < K && worse(heap_d[l + 1], heap_q[l + 1], heap_d[l], heap_q[l])) c = l + 1;
    if (!worse(heap_d[c], heap_q[c], d, q)) break;
    heap_d[i] = heap_d[c];
    heap_q[i] = heap_q[c];
    i = c;
  }
  heap_d[i] = d;
  heap_q[i] = q;
}
// The K-th distance so far (the sentinels' +inf until K points were offered).
float top_d() {
  return heap_d[0];
}

float distance2(vec3 a, vec3 b) {
  precise vec3 d = a - b;
  precise float r = d.x * d.x + d.y * d.y + d.z * d.z;
  return r;
}

// The same sum for the gap between a point and a box: never above the distance of a point inside.
float box_distance2(vec3 pt, vec3 lo, vec3 hi) {
  precise vec3 g = max(max(lo - pt, vec3(0.0)), pt - hi);
  precise float r = g.x * g.x + g.y * g.y + g.z * g.z;
  return r;
}

uint pixels() {
  return p.width * p.height;
}

vec3 point_at(int q) {
  return vec3(xyz[q], xyz[pixels() + q], xyz[2 * pixels() + q]);
}

// The walk position: phase, level, column, row in one word (levels < 16, coordinates < 8192).
int pack(int phase, int level, int x, int y) {
  return (phase << 30) | (level << 26) | (x << 13) | y;
}

void main() {
  const uint i = flat_index();
  if (i >= p.queries) return;
  const uint found = p.queries + i * uint(K);                            // [K] pixels
  const uint resume = p.queries * uint(1 + K) + i * uint(kResumeHeader + K);  // header, [K] bits
  const int pix = queries[i];
  if (p.pass == 0) {
    if (pix < 0 || uint(pix) >= pixels() || !(xyz[2 * pixels() + uint(pix)] > 0.0)) {
      state[i] = 2;
      return;
    }
    state[i] = 0;
  } else if (state[i] != 0) {
    return;
  }
  const vec3 pt = point_at(pix);
  const int qx = (pix % int(p.width)) >> TILE_SHIFT, qy = (pix / int(p.width)) >> TILE_SHIFT;

  int phase, level, x, y, cursor, end, spent;
  if (p.pass == 0) {
    for (int k = 0; k < K; ++k) {
      heap_d[k] = kInf;
      heap_q[k] = kNoPixel;
    }
    // The walk from the root would go down to the query's own leaf first (every box on the way
    // holds the query, the heap is all sentinels): start there.
    phase = kTest;
    level = 0;
    x = qx;
    y = qy;
    cursor = 0;
    end = 0;
    spent = 0;
  } else {
    for (int k = 0; k < K; ++k) {
      heap_d[k] = intBitsToFloat(state[resume + kResumeHeader + k]);
      heap_q[k] = state[found + k];
    }
    const int at = state[resume];
    phase = (at >> 30) & 3;
    level = (at >> 26) & 15;
    x = (at >> 13) & 0x1FFF;
    y = at & 0x1FFF;
    cursor = state[resume + 1];
    end = state[resume + 2];
    spent = state[resume + 3];
  }
  for (int it = 0; it < p.budget && phase != kDone; ++it) {
    if (phase == kTest) {
      bool keep = false;
      const int columns = level_columns(p.leaves_x, level);
      if (x < columns && y < level_columns(p.leaves_y, level)) {
        const int n = p.base[level] + y * columns + x;
        const vec4 lo = texelFetch(Boxes, 2 * n), hi = texelFetch(Boxes, 2 * n + 1);
        keep = lo.x <= hi.x && !(box_distance2(pt, lo.xyz, hi.xyz) > top_d());
        if (keep && level == 0) {
          cursor = floatBitsToInt(lo.w);
          end = floatBitsToInt(hi.w);
          phase = kScan;
        }
      }
      if (keep && level > 0) {
        // Down to the child nearer to the query on each axis.
        --level;
        x = 2 * x + ((qx >> level) > 2 * x ? 1 : 0);
        y = 2 * y + ((qy >> level) > 2 * y ? 1 : 0);
      } else if (!keep) {
        phase = kAdvance;
      }
    }
    if (phase == kScan) {
      const int n = min(end - cursor, ENTRIES);
      for (int u = 0; u < n; ++u) {
        const vec4 e = texelFetch(Entries, cursor + u);
        offer(distance2(pt, e.xyz), floatBitsToInt(e.w));
      }
      cursor += n;
      if (cursor >= end) phase = kAdvance;
    }
    if (phase == kAdvance) {
      if (level == p.top) {
        phase = kDone;
      } else {
        // Siblings in the order (near x, near y), (far x, near y), (near x, far y), (far x, far y).
        const int px = x >> 1, py = y >> 1;
        const int fx = (qx >> level) > 2 * px ? 1 : 0, fy = (qy >> level) > 2 * py ? 1 : 0;
        const int rank = ((x & 1) ^ fx) | (((y & 1) ^ fy) << 1);
        if (rank < 3) {
          x = 2 * px + (((rank + 1) & 1) ^ fx);
          y = 2 * py + (((rank + 1) >> 1) ^ fy);
          phase = kTest;
        } else {
          ++level;
          x = px;
          y = py;
        }
      }
    }
    ++spent;
  }

  const bool more = phase != kDone && p.last == 0;
  for (int k = 0; k < K; ++k) {
    state[found + k] = heap_q[k];
    if (more) state[resume + kResumeHeader + k] = floatBitsToInt(heap_d[k]);
  }
  if (more) {
    state[resume] = pack(phase, level, x, y);
    state[resume + 1] = cursor;
    state[resume + 2] = end;
    state[resume + 3] = spent;
    return;
  }
  state[i] = 1;
  // Never by construction: the passes cover the longest walk the structure allows.
  if (phase != kDone) atomicAdd(stats[0], 1);
  atomicMax(stats[1], spent);
  if (p.pass > 0) atomicAdd(stats[2], 1);
}
