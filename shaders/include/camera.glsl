// The camera tensor every preprocessing shader reads ([8] f32, written by the host from
// validated intrinsics, host/preprocess/camera.h): multiplications by host-computed reciprocals
// keep the results bit-identical to the CPU references.
#ifndef PVN3D_CAMERA_GLSL
#define PVN3D_CAMERA_GLSL

const uint kCamFx = 0, kCamFy = 1, kCamCx = 2, kCamCy = 3;
const uint kCamInvFx = 4, kCamInvFy = 5;
const uint kCamInvDepthScale = 7;  // metres per raw depth unit (word 6: raw units per metre)

#endif
