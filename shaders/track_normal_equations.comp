// Tracking, one point-to-plane ICP step's device part (one workgroup per tracked object): every
// model point of the object is put into the camera frame by the object's current pose
// (s = R p + t) and, when it faces the camera, projected to its nearest pixel (projective data
// association). The pixel's depth is back-projected (q) and its normal taken from the depth
// image (neighbour differences, no neighbour across a depth edge). A pair within `gate` metres
// whose point-to-plane residual r = n . (s - q) is below `tukey_c` adds Tukey's weight
// w = (1 - (r / c)^2)^2 times J J^T and J r to the 6x6 normal equations, J = [(s - t) x n, n]
// (the update rotates about the object's origin, so the sums stay object-sized). The counts
// behind the tracker's confidence and loss tests come with them.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "camera.glsl"

layout(binding = 0) readonly buffer Depth { uint depth[]; };     // [ceil(H W / 2)] u16 pairs
layout(binding = 1) readonly buffer Camera { float camera[]; };  // [8]
layout(binding = 2) readonly buffer Poses { float poses[]; };    // [S, 16]
layout(binding = 3) readonly buffer Model { vec4 model[]; };     // [classes, M, 2]: p, (n, has n)
layout(binding = 4) readonly buffer Counts { int counts[]; };    // [classes]
layout(binding = 5) writeonly buffer Sums { float sums[]; };     // [S, 36]

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint model_stride;  // M
  uint classes;
  float gate;     // metres: pairs (and depth disagreements) beyond it are not fitted
  float tukey_c;  // metres: residuals at or beyond it get weight 0
  float edge;     // metres: neighbours differing more in depth lie across an edge
  float min_z;    // metres: points nearer than this are behind the camera
  uint model_normals;  // 1: fit along the model's normal where it has one, not the depth's
} p;

const uint kWords = 36;
const uint kAtb = 21, kResidual2 = 27, kInliers = 28, kFront = 29, kInView = 30, kMeasured = 31,
           kSeeThrough = 32, kOccluded = 33;

shared float partial[gl_WorkGroupSize.x][kWords];

float depth_at(int x, int y) {
  const uint i = uint(y) * p.width + uint(x);
  return float((depth[i >> 1] >> (16 * (i & 1u))) & 0xFFFFu) * camera[kCamInvDepthScale];
}

vec3 backproject(int x, int y, float z) {
  return vec3((float(x) - camera[kCamCx]) * camera[kCamInvFx] * z,
              (float(y) - camera[kCamCy]) * camera[kCamInvFy] * z, z);
}

// The difference to the neighbour at (x + dx, y + dy), or else to the one opposite, that has depth
// and lies on the same surface; false when neither does.
bool tangent(int x, int y, int dx, int dy, float z, vec3 q, out vec3 along) {
  along = vec3(0.0);
  const int xf = x + dx, yf = y + dy;
  if (xf < int(p.width) && yf < int(p.height)) {
    const float zf = depth_at(xf, yf);
    if (zf > 0.0 && abs(zf - z) < p.edge) {
      along = backproject(xf, yf, zf) - q;
      return true;
    }
  }
  const int xb = x - dx, yb = y - dy;
  if (xb >= 0 && yb >= 0) {
    const float zb = depth_at(xb, yb);
    if (zb > 0.0 && abs(zb - z) < p.edge) {
      along = q - backproject(xb, yb, zb);
      return true;
    }
  }
  return false;
}

void main() {
  const uint slot = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  const uint base = slot * 16;
  const mat3 r = mat3(poses[base + 0], poses[base + 3], poses[base + 6],   // column 0
                      poses[base + 1], poses[base + 4], poses[base + 7],   // column 1
                      poses[base + 2], poses[base + 5], poses[base + 8]);  // column 2
  const vec3 t = vec3(poses[base + 9], poses[base + 10], poses[base + 11]);
  const bool tracked = poses[base + 12] != 0.0;
  const int cls = int(poses[base + 13]);
  const bool known = tracked && cls >= 0 && cls < int(p.classes);
  const uint count = known ? uint(counts[cls]) : 0u;
  const uint first = known ? uint(cls) * p.model_stride : 0u;
  float acc[kWords];
  [[unroll]] for (uint k = 0; k < kWords; ++k) acc[k] = 0.0;
  for (uint m = lid; m < count; m += gl_WorkGroupSize.x) {
    const vec3 point = model[2 * (first + m)].xyz;
    const vec4 normal = model[2 * (first + m) + 1];
    const vec3 s = r * point + t;
    const vec3 model_n = r * normal.xyz;
    if (normal.w != 0.0 && dot(model_n, s) >= 0.0) continue;  // faces away
    acc[kFront] += 1.0;
    if (!(s.z > p.min_z)) continue;
    const float u = camera[kCamFx] * (s.x / s.z) + camera[kCamCx];
    const float v = camera[kCamFy] * (s.y / s.z) + camera[kCamCy];
    if (!(u >= -0.5 && v >= -0.5 && u < float(p.width) - 0.5 && v < float(p.height) - 0.5))
      continue;
    acc[kInView] += 1.0;
    const int x = min(int(floor(u + 0.5)), int(p.width) - 1);
    const int y = min(int(floor(v + 0.5)), int(p.height) - 1);
    const float z = depth_at(x, y);
    if (!(z > 0.0)) continue;
    const vec3 q = backproject(x, y, z);
    vec3 du, dv;
    if (!tangent(x, y, 1, 0, z, q, du) || !tangent(x, y, 0, 1, z, q, dv)) continue;
    vec3 n = cross(du, dv);
    const float len = length(n);
    if (!(len > 1e-12)) continue;
    n = n / len;
    if (dot(n, q) > 0.0) n = -n;  // towards the camera
    if (p.model_normals != 0u && normal.w != 0.0) n = model_n;
    acc[kMeasured] += 1.0;
    if (z > s.z + p.gate) {
      acc[kSeeThrough] += 1.0;  // the object should hide what the camera sees
      continue;
    }
    if (z < s.z - p.gate) {
      acc[kOccluded] += 1.0;
      continue;
    }
    const vec3 diff = s - q;
    if (dot(diff, diff) > p.gate * p.gate) continue;
    const float res = dot(n, diff);
    if (!(abs(res) < p.tukey_c)) continue;
    const float a = res / p.tukey_c;
    const float w = (1.0 - a * a) * (1.0 - a * a);
    float jac[6];
    const vec3 rot = cross(s - t, n);
    jac[0] = rot.x; jac[1] = rot.y; jac[2] = rot.z;
    jac[3] = n.x; jac[4] = n.y; jac[5] = n.z;
    uint k = 0;
    [[unroll]] for (uint i = 0; i < 6; ++i) {
      [[unroll]] for (uint j = i; j < 6; ++j) acc[k++] += w * jac[i] * jac[j];
      acc[kAtb + i] += w * jac[i] * res;
    }
    acc[kResidual2] += res * res;
    acc[kInliers] += 1.0;
  }
  [[unroll]] for (uint k = 0; k < kWords; ++k) partial[lid][k] = acc[k];
  barrier();
  for (uint width = gl_WorkGroupSize.x / 2; width > 0; width /= 2) {
    if (lid < width) {
      [[unroll]] for (uint k = 0; k < kWords; ++k) partial[lid][k] += partial[lid + width][k];
    }
    barrier();
  }
  if (lid < kWords) sums[slot * kWords + lid] = partial[0][lid];
}
