// A camera frame's depth at the model's size, in metres (kernels/frame_resample.h): the frame
// pixel nearest to each model pixel's centre (never a blend: an edge between an object and its
// background must not invent a depth in between), then depth_to_metres' rule: z = raw * (1 /
// depth scale) where raw > 1e-6 and finite, else 0. u16 (little-endian) or f32 depth, any row
// stride; one invocation per model pixel on a 2-D grid.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "camera.glsl"
#include "frame_geometry.glsl"

layout(binding = 0) readonly buffer Frame { uint words[]; };     // the frame's bytes
layout(binding = 1) readonly buffer Geometry { int geo[]; };     // [16]
layout(binding = 2) readonly buffer Camera { float camera[]; };  // [8]
layout(binding = 3) writeonly buffer Depth { float depth[]; };   // [H, W] metres

layout(push_constant) uniform Push {
  int H;
  int W;
} p;

// floor(x + 1/2) for the centre x = (base + a (2u + 1)) / (2b) - 1/2 (never negative).
int nearest(int base, int u, int size) {
  const int n = base + geo[kGeoA] * (2 * u + 1);
  return min(n / (2 * geo[kGeoB]), size - 1);
}

void main() {
  const int u = int(gl_GlobalInvocationID.x);
  const int v = int(gl_GlobalInvocationID.y);
  if (u >= p.W || v >= p.H) return;
  const int x = nearest(geo[kGeoBx], u, geo[kGeoWidth]);
  const int y = nearest(geo[kGeoBy], v, geo[kGeoHeight]);
  const bool f32 = geo[kGeoDepthF32] != 0;
  const uint at = uint(y) * uint(geo[kGeoStride]) + uint(x) * (f32 ? 4u : 2u);
  const uint word = words[at >> 2];
  const float d = f32 ? uintBitsToFloat(word) : float((word >> (8 * (at & 3))) & 0xFFFFu);
  precise float z = d * camera[kCamInvDepthScale];
  depth[v * p.W + u] = d > 1e-6 && !isinf(d) ? z : 0.0;
}
