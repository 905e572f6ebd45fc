// Per-point class labels from a label image of the camera frame's size (kernels/gather_labels.h):
// point n, sampled at model pixel choose[n] = v * W + u, takes the u16 label of the frame pixel
// nearest to that model pixel's centre, by resample_depth's nearest rule (kernels/
// frame_resample.h), so a point gets the label of exactly the pixel its depth came from. Labels
// of `classes` or more, and indices outside [0, H W), give 0 (background). One invocation per
// point.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "frame_geometry.glsl"

layout(binding = 0) readonly buffer Frame { uint words[]; };  // the label image's bytes (u16)
layout(binding = 1) readonly buffer Geometry { int geo[]; };  // [16]
layout(binding = 2) readonly buffer Choose { int choose[]; }; // [N] model pixel per point
layout(binding = 3) writeonly buffer Labels { int labels[]; }; // [N]

layout(push_constant) uniform Push {
  int H;
  int W;
  int n;
  int classes;
} p;

// floor(x + 1/2) for the centre x = (base + a (2u + 1)) / (2b) - 1/2 (never negative).
int nearest(int base, int u, int size) {
  const int m = base + geo[kGeoA] * (2 * u + 1);
  return min(m / (2 * geo[kGeoB]), size - 1);
}

void main() {
  const int i = int(flat_index());
  if (i >= p.n) return;
  const int k = choose[i];
  int label = 0;
  if (k >= 0 && k < p.H * p.W) {
    const int x = nearest(geo[kGeoBx], k % p.W, geo[kGeoWidth]);
    const int y = nearest(geo[kGeoBy], k / p.W, geo[kGeoHeight]);
    const uint at = uint(y) * uint(geo[kGeoStride]) + uint(x) * 2u;
    const int value = int((words[at >> 2] >> (8 * (at & 3))) & 0xFFFFu);
    label = value < p.classes ? value : 0;
  }
  labels[i] = label;
}
