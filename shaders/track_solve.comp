// Tracking, one point-to-plane ICP step's solve (one invocation per tracked object): the 6x6
// normal equations reduced by track_normal_equations, damped (Levenberg-Marquardt: the diagonal
// times 1 + damping), solved by Cholesky for x = (omega, v); the step is limited to max_rotation
// radians and max_translation metres, and the pose becomes R' = exp(omega) R, t' = t + v,
// re-orthonormalised so float rounding cannot build up over frames. An object with fewer than
// min_inliers pairs, or whose system is not positive definite, keeps its pose.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) readonly buffer Poses { float poses[]; };  // [S, 16]
layout(binding = 1) readonly buffer Sums { float sums[]; };    // [S, 36]
layout(binding = 2) writeonly buffer Next { float next[]; };   // [S, 16]

layout(push_constant) uniform Push {
  uint slots;
  float min_inliers;
  float damping;
  float max_rotation;
  float max_translation;
} p;

const uint kWords = 36;
const uint kAtb = 21, kInliers = 28;

void main() {
  const uint slot = flat_index();
  if (slot >= p.slots) return;
  const uint base = slot * 16, sb = slot * kWords;
  float pose[16];
  [[unroll]] for (uint k = 0; k < 16; ++k) pose[k] = poses[base + k];
  bool solve = pose[12] != 0.0 && sums[sb + kInliers] >= p.min_inliers;
  float a[6][6];
  float b[6];
  uint k = 0;
  [[unroll]] for (uint i = 0; i < 6; ++i) {
    [[unroll]] for (uint j = i; j < 6; ++j) {
      a[i][j] = sums[sb + k];
      a[j][i] = sums[sb + k];
      ++k;
    }
    b[i] = -sums[sb + kAtb + i];
  }
  [[unroll]] for (uint i = 0; i < 6; ++i) a[i][i] *= 1.0 + p.damping;
  // Cholesky, a = L L^T, L in the lower triangle of a.
  [[unroll]] for (uint j = 0; j < 6; ++j) {
    float d = a[j][j];
    [[unroll]] for (uint m = 0; m < j; ++m) d -= a[j][m] * a[j][m];
    if (!(d > 0.0)) solve = false;
    const float l = sqrt(max(d, 1e-30));
    a[j][j] = l;
    [[unroll]] for (uint i = j + 1; i < 6; ++i) {
      float s = a[i][j];
      [[unroll]] for (uint m = 0; m < j; ++m) s -= a[i][m] * a[j][m];
      a[i][j] = s / l;
    }
  }
  float x[6];
  [[unroll]] for (uint i = 0; i < 6; ++i) {
    float s = b[i];
    [[unroll]] for (uint m = 0; m < i; ++m) s -= a[i][m] * x[m];
    x[i] = s / a[i][i];
  }
  [[unroll]] for (uint ii = 0; ii < 6; ++ii) {
    const uint i = 5 - ii;
    float s = x[i];
    [[unroll]] for (uint m = i + 1; m < 6; ++m) s -= a[m][i] * x[m];
    x[i] = s / a[i][i];
  }
  const vec3 omega = vec3(x[0], x[1], x[2]);
  const vec3 v = vec3(x[3], x[4], x[5]);
  const float angle = length(omega), shift = length(v);
  float scale = 1.0;
  if (angle > p.max_rotation) scale = min(scale, p.max_rotation / angle);
  if (shift > p.max_translation) scale = min(scale, p.max_translation / shift);
  if (!(angle == angle && shift == shift)) solve = false;  // NaN
  if (solve) {
    const vec3 w = omega * scale;
    const float theta = angle * scale;
    // Rodrigues: exp([w]x) = I + sin(theta) K + (1 - cos(theta)) K^2, K = [w / theta]x.
    mat3 d = mat3(1.0);
    if (theta > 1e-12) {
      const vec3 e = w / theta;
      const mat3 kx = mat3(0.0, e.z, -e.y, -e.z, 0.0, e.x, e.y, -e.x, 0.0);  // columns
      d = mat3(1.0) + sin(theta) * kx + (1.0 - cos(theta)) * (kx * kx);
    }
    const mat3 r = mat3(pose[0], pose[3], pose[6], pose[1], pose[4], pose[7], pose[2], pose[5],
                        pose[8]);
    const mat3 rn = d * r;
    // Gram-Schmidt on the columns.
    const vec3 c0 = normalize(rn[0]);
    const vec3 c1 = normalize(rn[1] - dot(c0, rn[1]) * c0);
    const vec3 c2 = cross(c0, c1);
    pose[0] = c0.x; pose[3] = c0.y; pose[6] = c0.z;
    pose[1] = c1.x; pose[4] = c1.y; pose[7] = c1.z;
    pose[2] = c2.x; pose[5] = c2.y; pose[8] = c2.z;
    pose[9] += v.x * scale;
    pose[10] += v.y * scale;
    pose[11] += v.z * scale;
  }
  [[unroll]] for (uint k = 0; k < 16; ++k) next[base + k] = pose[k];
}
