// Normals as PVN3D gets them from PCL (docs/pvn3d-notes.md 3.4): PCA of the K = 50 nearest
// neighbours (the point itself included), two-pass covariance, the eigenvector of the smallest
// eigenvalue, oriented toward the camera at the origin (n . p <= 0); 0 where the point has fewer
// than 3 neighbours or they all coincide (PCL's NaN, which PVN3D turns into 0).
//
// One invocation per query pixel (the sampled points: the only normals PVN3D keeps).
//
// Full cloud (YCB): the neighbours are every valid pixel, and the spatial structure is the image
// itself: every point sits at its own pixel. The search scans a window of pixels around the
// point, ring by ring, then proves the result exact: a point outside the window lies beyond one
// of the planes through the camera centre and the window's edges, so it is at least the distance
// from p to that plane away. Once the K-th distance found is below the nearest such plane (sides
// at the image border do not count), no point outside can be nearer; the window grows until that
// holds.
//
// SAMPLED (LineMOD): the neighbours are the sampled points themselves, `member` their
// multiplicities (wrap-padding takes points twice, and PCL's kd-tree sees every copy); the same
// window search over the pixels with member > 0. A search that reaches max_radius unproven falls
// back to a brute-force scan of the N sampled points, exact by construction.
//
// Ties are broken by pixel index, as the CPU reference does.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "camera.glsl"
layout(constant_id = 1) const int K = 50;
layout(constant_id = 2) const bool SAMPLED = false;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };          // [3, H, W]
layout(binding = 1) readonly buffer Queries { int queries[]; };    // [Q] pixels
layout(binding = 6) readonly buffer Member { int member[]; };      // [H, W] (SAMPLED)
layout(binding = 2) readonly buffer Camera { float camera[]; };    // [8]
layout(binding = 3) writeonly buffer Normals { float normals[]; };  // [3, Q]
// [4]: points whose search hit max_radius before it could prove the result exact, the largest
// radius any search needed. Cleared by knn_normals_clear.
layout(binding = 4) buffer Stats { int stats[]; };
layout(binding = 5) uniform textureBuffer Cands;  // [Q] (SAMPLED), knn_candidates

layout(push_constant) uniform Push {
  uint width;
  uint height;
  int first_radius;
  int max_radius;  // lavapipe ends an invocation's loops after 65535 iterations in all
  uint queries;
} p;

// A max-heap of the K best (distance^2, pixel) pairs so far.
float heap_d[K];
int heap_q[K];
int heap_size = 0;

bool worse(float da, int qa, float db, int qb) {
  return da > db || (da == db && qa > qb);
}

void heap_offer(float d, int q) {
  int i;
  if (heap_size < K) {
    // Sift up.
    i = heap_size++;
    while (i > 0) {
      const int parent = (i - 1) / 2;
      if (!worse(d, q, heap_d[parent], heap_q[parent])) break;
      heap_d[i] = heap_d[parent];
      heap_q[i] = heap_q[parent];
      i = parent;
    }
  } else {
    if (!worse(heap_d[0], heap_q[0], d, q)) return;
    // Replace the worst and sift down.
    i = 0;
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
  }
  heap_d[i] = d;
  heap_q[i] = q;
}

uint pixels() {
  return p.width * p.height;
}

vec3 point_at(int q) {
  return vec3(xyz[q], xyz[pixels() + q], xyz[2 * pixels() + q]);
}

bool valid_at(int q) {
  return xyz[2 * pixels() + q] > 0.0;
}

// How often pixel q is in the cloud.
int copies_at(int q) {
  return SAMPLED ? member[q] : (valid_at(q) ? 1 : 0);
}

float distance2(vec3 a, vec3 b) {
  precise vec3 d = a - b;
  precise float r = d.x * d.x + d.y * d.y + d.z * d.z;
  return r;
}

// Distance from p to the plane through the origin that contains the pixel line at coordinate
// `edge` (pixels, half-way between the window's last column or row and the next); axis 0: x/u,
// 1: y/v.
float plane_distance(vec3 pt, int axis, float edge) {
  const float a = (edge - camera[kCamCx + axis]) * camera[kCamInvFx + axis];
  return abs(pt[axis] - a * pt.z) / sqrt(1.0 + a * a);
}

// Distance below which no point outside the window of radius r can be; 1e30 when the window
// covers the image.
float outside_bound(vec3 pt, int u, int v, int r) {
  float b = 1e30;
  if (u + r < int(p.width) - 1) b = min(b, plane_distance(pt, 0, float(u + r) + 0.5));
  if (u - r > 0) b = min(b, plane_distance(pt, 0, float(u - r) - 0.5));
  if (v + r < int(p.height) - 1) b = min(b, plane_distance(pt, 1, float(v + r) + 0.5));
  if (v - r > 0) b = min(b, plane_distance(pt, 1, float(v - r) - 0.5));
  return b;
}

void offer_pixel(vec3 pt, int q) {
  const int copies = copies_at(q);
  if (copies == 0) return;
  const float d = distance2(pt, point_at(q));
  heap_offer(d, q);
  // Repeats only exist where wrap-padding took every valid point (small clouds).
  for (int c = 1; c < copies; ++c) heap_offer(d, q);
}

// Offers the pixels of window r that are not in window `done` (-1: none yet).
void scan_ring(vec3 pt, int u, int v, int done, int r) {
  const int v0 = max(v - r, 0), v1 = min(v + r, int(p.height) - 1);
  const int u0 = max(u - r, 0), u1 = min(u + r, int(p.width) - 1);
  for (int y = v0; y <= v1; ++y) {
    const bool inner_row = done >= 0 && abs(y - v) <= done;
    for (int x = u0; x <= u1; ++x) {
      if (inner_row && abs(x - u) <= done) {
        x = u + done;  // skip the inner window's columns
        continue;
      }
      offer_pixel(pt, y * int(p.width) + x);
    }
  }
}

// Eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix: cyclic Jacobi rotations.
vec3 smallest_eigenvector(mat3 a) {
  mat3 v = mat3(1.0);
  for (int sweep = 0; sweep < 5; ++sweep) {
    for (int pq = 0; pq < 3; ++pq) {
      const int i = pq == 2 ? 1 : 0;
      const int j = pq == 0 ? 1 : 2;
      const float aij = a[j][i];
      if (abs(aij) <= 1e-30) continue;
      const float theta = (a[j][j] - a[i][i]) / (2.0 * aij);
      const float t = sign(theta) / (abs(theta) + sqrt(theta * theta + 1.0)) +
                      (theta == 0.0 ? 1.0 : 0.0);
      const float c = inversesqrt(t * t + 1.0);
      const float s = t * c;
      mat3 r = mat3(1.0);
      r[i][i] = c;
      r[j][j] = c;
      r[j][i] = s;
      r[i][j] = -s;
      a = transpose(r) * a * r;
      v = v * r;
    }
  }
  int best = 0;
  if (a[1][1] < a[best][best]) best = 1;
  if (a[2][2] < a[best][best]) best = 2;
  return v[best];
}

// The window search; false when max_radius stopped it before it was proven exact.
bool search_window(vec3 pt, int pix) {
  const int u = pix % int(p.width), v = pix / int(p.width);
  const int full = int(max(p.width, p.height));
  int done = -1;
  int r = min(p.first_radius, p.max_radius);
  bool certified = false;
  while (true) {
    // The first window ring by ring from the inside out: the nearest pixels come first, so once
    // the heap is full most later candidates are turned away by one comparison with its top.
    // Growth adds one annulus, scanned row by row (fewer loop iterations than rings; its pixels
    // are mostly farther than the heap's already).
    if (done < 0) {
      for (int ring = 0; ring <= r; ++ring) scan_ring(pt, u, v, ring - 1, ring);
    } else {
      scan_ring(pt, u, v, done, r);
    }
    done = r;
    const float bound = outside_bound(pt, u, v, r);
    if (bound >= 1e30 || (heap_size == K && heap_d[0] < bound * bound)) {
      certified = true;
      break;
    }
    if (r >= p.max_radius || r >= full) break;
    int next = 2 * r;
    if (heap_size == K) {
      // The bound grows about linearly with r: aim straight for the radius it needs.
      const float need = (float(r) + 0.5) * sqrt(heap_d[0]) / max(bound, 1e-12) * 1.1;
      next = max(r + 1, int(ceil(min(need, float(full)))));
    }
    r = min(next, p.max_radius);
  }
  atomicMax(stats[1], done);
  return certified;
}

void main() {
  const uint i = flat_index();
  if (i >= p.queries) return;
  normals[i] = 0.0;
  normals[p.queries + i] = 0.0;
  normals[2 * p.queries + i] = 0.0;
  const int pix = queries[i];
  if (!valid_at(pix)) return;
  const vec3 pt = point_at(pix);
  if (!search_window(pt, pix)) {
    if (SAMPLED) {
      // Every sampled point (with its repeats) is in the candidate list: scan it all.
      heap_size = 0;
      for (int j = 0; j < int(p.queries); ++j) {
        const vec4 c = texelFetch(Cands, j);
        if (floatBitsToInt(c.w) >= 0) heap_offer(distance2(pt, c.xyz), floatBitsToInt(c.w));
      }
    } else {
      atomicAdd(stats[0], 1);
    }
  }
  if (heap_size < 3) return;

  // Two passes, relative to the point itself (small numbers, no cancellation).
  vec3 mean = vec3(0.0);
  for (int k = 0; k < heap_size; ++k) mean += point_at(heap_q[k]) - pt;
  mean /= float(heap_size);
  mat3 cov = mat3(0.0);
  for (int k = 0; k < heap_size; ++k) {
    const vec3 d = point_at(heap_q[k]) - pt - mean;
    cov += outerProduct(d, d);
  }
  cov /= float(heap_size);
  if (cov[0][0] + cov[1][1] + cov[2][2] <= 0.0) return;
  vec3 n = normalize(smallest_eigenvector(cov));
  if (dot(n, pt) > 0.0) n = -n;
  normals[i] = n.x;
  normals[p.queries + i] = n.y;
  normals[2 * p.queries + i] = n.z;
}
