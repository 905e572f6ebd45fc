// The geometry tensor of resample_color and resample_depth ([16] i32, written by the host per
// frame: kernels/frame_resample.h, frame_geometry_tensor(), which also explains the mapping).
#ifndef PVN3D_FRAME_GEOMETRY_GLSL
#define PVN3D_FRAME_GEOMETRY_GLSL

const int kGeoWidth = 0, kGeoHeight = 1;  // the frame's size in pixels
const int kGeoStride = 2;                 // bytes from one row to the next
const int kGeoPixelBytes = 3;             // 3 or 4 for colour, 2 or 4 for depth
const int kGeoChannel0 = 4;               // 4, 5, 6: byte of the model's channel c in a pixel
const int kGeoA = 7, kGeoB = 8;           // scale a / b source pixels per model pixel
const int kGeoBx = 9, kGeoBy = 10;        // b Wf - a Wm, b Hf - a Hm
const int kGeoDepthF32 = 11;              // 1: f32 depth, 0: u16 depth

#endif
