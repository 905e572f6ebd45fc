// Shared by the fill_* shaders (kernels/fill_depth.h: ip_basic's fill_in_multiscale as PVN3D runs
// it for YCB). Images are H x W f32 in "inverted" depth (max_depth - metres) between
// the first and the last pass; a value counts as valid above 0.01 and as empty below it, as in
// ip_basic.
#ifndef PVN3D_FILL_DEPTH_GLSL
#define PVN3D_FILL_DEPTH_GLSL

layout(push_constant) uniform Push {
  uint width;
  uint height;
  float max_depth;
} p;

// ip_basic's top mask: rows above a column's first valid row are left alone by the later fills.
bool below_top(int x, int y, int top_row) {
  return y >= top_row;
}

#endif
