// Winograd F(TILE x TILE, 3 x 3) input transform (kernels/conv2d_winograd.h): for every input
// channel ci and tile t of one band of tile rows, the A x A patch d (A = TILE + 2) starting at
// (TILE * ty - pad_h, TILE * tx - pad_w), zero outside the image, becomes V = B^T d B, stored as
// component e = i * A + j at V[e * estride + ci * Tpad + t]. Tiles T..Tpad-1 pad the GEMM's N to
// a multiple of 8 and are written as zeros.
//
// One invocation per channel and 4 consecutive tiles (Tpad is a multiple of 8): it stores each
// component of the 4 tiles as one vec4 (~13 % faster on lavapipe than 4 invocations storing a float
// each; the transform is store-bound: reading the patches as rgba32f texels gained nothing).
// Tiles along x, so neighbouring lanes read neighbouring patches and store neighbouring vec4s.
#version 450
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_samplerless_texture_functions : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int TILE = 4;  // 2: F(2x2, 3x3), 4: F(4x4, 3x3)

layout(binding = 0) uniform textureBuffer X;  // Cin x H x W, r32f (r16f for f16 features)
layout(binding = 1) writeonly buffer V { vec4 v[]; };  // A*A components x estride (vec4s)

layout(push_constant) uniform Push {
  int Cin;
  int H;
  int W;
  int pad_h;
  int pad_w;
  int tiles_x;
  int row0;  // first tile row of the band
  int T;     // tiles in the band
  int Tpad;
  int estride;
} p;

const int A = TILE + 2;

// B^T applied to one column (or row) of the patch.
void transform(inout float d[6]) {
  if (TILE == 2) {
    const float r0 = d[0] - d[2];
    const float r1 = d[1] + d[2];
    const float r2 = d[2] - d[1];
    const float r3 = d[1] - d[3];
    d[0] = r0; d[1] = r1; d[2] = r2; d[3] = r3;
  } else {
    const float r0 = 4.0 * d[0] - 5.0 * d[2] + d[4];
    const float r1 = -4.0 * (d[1] + d[2]) + d[3] + d[4];
    const float r2 = 4.0 * (d[1] - d[2]) - d[3] + d[4];
    const float r3 = 2.0 * (d[3] - d[1]) - d[2] + d[4];
    const float r4 = 2.0 * (d[1] - d[3]) - d[2] + d[4];
    const float r5 = 4.0 * d[1] - 5.0 * d[3] + d[5];
    d[0] = r0; d[1] = r1; d[2] = r2; d[3] = r3; d[4] = r4; d[5] = r5;
  }
}

// The transform of tile t into res (zeros for the padding tiles past the band's T).
void tile_transform(int t, int ci, out float res[36]) {
  if (t >= p.T) {
    [[unroll]] for (int e = 0; e < A * A; ++e) res[e] = 0.0;
    return;
  }
  const int ty = p.row0 + t / p.tiles_x;
  const int tx = t - (t / p.tiles_x) * p.tiles_x;
  const int iy0 = ty * TILE - p.pad_h;
  const int ix0 = tx * TILE - p.pad_w;
  const int plane = ci * p.H * p.W;
  int col[6];
  float inside[6];
  [[unroll]] for (int j = 0; j < A; ++j) {
    col[j] = clamp(ix0 + j, 0, p.W - 1);
    inside[j] = ix0 + j >= 0 && ix0 + j < p.W ? 1.0 : 0.0;
  }
  float d[6][6];
  [[unroll]] for (int i = 0; i < A; ++i) {
    const int iy = iy0 + i;
    const float row_in = iy >= 0 && iy < p.H ? 1.0 : 0.0;
    const int row = plane + clamp(iy, 0, p.H - 1) * p.W;
    [[unroll]] for (int j = 0; j < A; ++j)
      d[i][j] = texelFetch(X, row + col[j]).r * inside[j] * row_in;
  }
  [[unroll]] for (int j = 0; j < A; ++j) {
    float c[6];
    [[unroll]] for (int i = 0; i < A; ++i) c[i] = d[i][j];
    transform(c);
    [[unroll]] for (int i = 0; i < A; ++i) d[i][j] = c[i];
  }
  [[unroll]] for (int i = 0; i < A; ++i) {
    float r[6];
    [[unroll]] for (int j = 0; j < A; ++j) r[j] = d[i][j];
    transform(r);
    [[unroll]] for (int j = 0; j < A; ++j) res[i * A + j] = r[j];
  }
}

void main() {
  const int t4 = int(gl_GlobalInvocationID.x) * 4;
  const int ci = int(gl_GlobalInvocationID.y);
  if (t4 >= p.Tpad || ci >= p.Cin) return;
  float r0[36], r1[36], r2[36], r3[36];
  tile_transform(t4, ci, r0);
  tile_transform(t4 + 1, ci, r1);
  tile_transform(t4 + 2, ci, r2);
  tile_transform(t4 + 3, ci, r3);
  const int dst = (ci * p.Tpad + t4) / 4;
  [[unroll]] for (int e = 0; e < A * A; ++e)
    v[e * (p.estride / 4) + dst] = vec4(r0[e], r1[e], r2[e], r3[e]);
}
