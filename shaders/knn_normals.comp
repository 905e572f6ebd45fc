// Normals as PCL's NormalEstimation computes them for PVN3D (docs/pvn3d-notes.md section 3.4),
// from the K neighbours knn_search.comp found for every query: PCA of the neighbours (the point itself included),
// two-pass covariance, the eigenvector of the smallest eigenvalue, oriented toward the camera at
// the origin (n . p <= 0); 0 where the point has no depth, fewer than 3 neighbours or they all
// coincide (PCL's NaN, which PVN3D turns into 0). One invocation per query.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const int K = 50;

layout(binding = 0) readonly buffer Xyz { float xyz[]; };          // [3, H, W]
layout(binding = 1) readonly buffer Queries { int queries[]; };    // [Q] pixels
layout(binding = 2) readonly buffer State { int state[]; };        // knn_search.comp
layout(binding = 3) writeonly buffer Normals { float normals[]; };  // [3, Q]

layout(push_constant) uniform Push {
  uint pixels;
  uint queries;
} p;

const int kNoPixel = 0x7FFFFFFF;

vec3 point_at(int q) {
  return vec3(xyz[q], xyz[p.pixels + q], xyz[2 * p.pixels + q]);
}

// Eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix: cyclic Jacobi rotations.
vec3 smallest_eigenvector(mat3 a) {
  mat3 v = mat3(1.0);
  [[unroll]] for (int sweep = 0; sweep < 5; ++sweep) {
    [[unroll]] for (int pq = 0; pq < 3; ++pq) {
      const int i = pq == 2 ? 1 : 0;
      const int j = pq == 0 ? 1 : 2;
      const float aij = a[j][i];
      if (abs(aij) > 1e-30) {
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
  }
  int best = 0;
  if (a[1][1] < a[best][best]) best = 1;
  if (a[2][2] < a[best][best]) best = 2;
  return v[best];
}

void main() {
  const uint i = flat_index();
  if (i >= p.queries) return;
  vec3 n = vec3(0.0);
  if (state[i] == 1) {
    const vec3 pt = point_at(queries[i]);
    const uint found = p.queries + i * uint(K);
    // Two passes, relative to the point itself (small numbers, no cancellation).
    int count = 0;
    vec3 mean = vec3(0.0);
    for (int k = 0; k < K; ++k) {
      const int q = state[found + k];
      if (q == kNoPixel) continue;
      mean += point_at(q) - pt;
      ++count;
    }
    mean /= float(max(count, 1));
    mat3 cov = mat3(0.0);
    for (int k = 0; k < K; ++k) {
      const int q = state[found + k];
      if (q == kNoPixel) continue;
      const vec3 d = point_at(q) - pt - mean;
      cov += outerProduct(d, d);
    }
    cov /= float(max(count, 1));
    if (count >= 3 && cov[0][0] + cov[1][1] + cov[2][2] > 0.0) {
      n = normalize(smallest_eigenvector(cov));
      if (dot(n, pt) > 0.0) n = -n;
    }
  }
  normals[i] = n.x;
  normals[p.queries + i] = n.y;
  normals[2 * p.queries + i] = n.z;
}
