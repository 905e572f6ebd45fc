// add / mul of two tensors with NumPy broadcasting (up to rank 4), optionally followed by ReLU.
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const uint OP = 0;              // 0: add, 1: mul
layout(constant_id = 2) const bool BROADCAST = false;   // false: a, b, out all the same shape
layout(constant_id = 3) const bool RELU = false;

layout(binding = 0) readonly buffer A { float a[]; };
layout(binding = 1) readonly buffer B { float b[]; };
layout(binding = 2) writeonly buffer Out { float o[]; };

layout(push_constant) uniform Push {
  uint count;
  uint dims[4];      // output shape, right-aligned, leading 1s
  uint a_stride[4];  // 0 where a is broadcast
  uint b_stride[4];
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.count) return;
  uint ia = i;
  uint ib = i;
  if (BROADCAST) {
    uint rest = i;
    ia = 0;
    ib = 0;
    for (int d = 3; d >= 0; --d) {
      const uint c = rest % p.dims[d];
      rest /= p.dims[d];
      ia += c * p.a_stride[d];
      ib += c * p.b_stride[d];
    }
  }
  float r = OP == 0 ? a[ia] + b[ib] : a[ia] * b[ib];
  if (RELU) r = max(r, 0.0);
  o[i] = r;
}
