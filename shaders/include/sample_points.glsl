// Shared by the sample_* shaders (kernels/sample_points.h describes the op). The info output:
#ifndef PVN3D_SAMPLE_POINTS_GLSL
#define PVN3D_SAMPLE_POINTS_GLSL

const uint kInfoValid = 0;     // M, the valid pixels (depth > 0)
const uint kInfoTooFew = 1;    // 1 when M < min_points: the frame has no usable result
const uint kInfoSampled = 2;   // N
const uint kInfoMinPoints = 3;

layout(push_constant) uniform Push {
  uint pixels;
  uint n;           // points to sample
  uint min_points;
  uint blocks;      // scan blocks: word `blocks` of a scan's sums holds its total
} p;

#endif
