// A camera frame's colour at the model's size (kernels/frame_resample.h): bilinear at each model
// pixel's centre mapped into the frame's centred crop, clamped to the edge pixels, in the model's
// channel order, 0-255. The frame's bytes are packed four to a word, little-endian; its size,
// stride, pixel layout and the mapping come from the geometry tensor, so the one recorded
// dispatch takes frames of any size. One invocation per model pixel on a 2-D grid (x, y): no
// per-pixel division of a flat index.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
#include "frame_geometry.glsl"

layout(binding = 0) readonly buffer Frame { uint words[]; };    // the frame's bytes
layout(binding = 1) readonly buffer Geometry { int geo[]; };    // [16]
layout(binding = 2) writeonly buffer Rgb { float rgb[]; };      // [3, H, W]

layout(push_constant) uniform Push {
  int H;
  int W;
} p;

uint byte_at(uint i) {
  return (words[i >> 2] >> (8 * (i & 3))) & 0xFFu;
}

// Along one axis: the frame pixels i0 <= i1 around model pixel u's centre and the weight t of i1.
// The centre is at (base + a (2u + 1) - b) / (2b) in the frame; its floor and fraction come from
// integer division, exact for every size the host allows.
void source(int base, int u, int size, out int i0, out int i1, out float t) {
  const int b2 = 2 * geo[kGeoB];
  const int m = base + geo[kGeoA] * (2 * u + 1) - geo[kGeoB];
  const int q = m >= 0 ? m / b2 : -((b2 - 1 - m) / b2);  // floor(m / 2b)
  if (q < 0) {
    i0 = 0;
    i1 = 0;
    t = 0.0;
  } else if (q >= size - 1) {
    i0 = size - 1;
    i1 = size - 1;
    t = 0.0;
  } else {
    i0 = q;
    i1 = q + 1;
    t = float(m - q * b2) / float(b2);
  }
}

void main() {
  const int u = int(gl_GlobalInvocationID.x);
  const int v = int(gl_GlobalInvocationID.y);
  if (u >= p.W || v >= p.H) return;
  int x0, x1, y0, y1;
  float tx, ty;
  source(geo[kGeoBx], u, geo[kGeoWidth], x0, x1, tx);
  source(geo[kGeoBy], v, geo[kGeoHeight], y0, y1, ty);
  const uint stride = uint(geo[kGeoStride]);
  const uint bpp = uint(geo[kGeoPixelBytes]);
  const uint top = uint(y0) * stride, bottom = uint(y1) * stride;
  const uint left = uint(x0) * bpp, right = uint(x1) * bpp;
  [[unroll]] for (int c = 0; c < 3; ++c) {
    const uint off = uint(geo[kGeoChannel0 + c]);
    const float p00 = float(byte_at(top + left + off));
    const float p01 = float(byte_at(top + right + off));
    const float p10 = float(byte_at(bottom + left + off));
    const float p11 = float(byte_at(bottom + right + off));
    const float upper = p00 + tx * (p01 - p00);
    const float lower = p10 + tx * (p11 - p10);
    rgb[(c * p.H + v) * p.W + u] = upper + ty * (lower - upper);
  }
}
