// The external-device test's "camera pipeline" (tests/runtime/external_device_test.cpp): copies
// `words` u32 words from a host-visible buffer into the application's device buffer, standing in
// for a compute shader that writes a frame pvn3d then reads without a host copy.
#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Source { uint source[]; };
layout(std430, binding = 1) writeonly buffer Frame { uint frame[]; };
layout(push_constant) uniform Push { uint words; };
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < words) frame[i] = source[i];
}
