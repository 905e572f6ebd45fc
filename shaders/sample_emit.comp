// Sampling, the result. M > N: the marked ranks in raster order. 0 < M <= N: every valid point,
// then again from the first (np.pad 'wrap'). `member` counts how often each pixel was taken
// (the sampled-cloud normals weigh duplicates like PCL would see them). M = 0: choose is all
// pixel 0 (the info says the frame is unusable).
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
#include "sample_points.glsl"

layout(binding = 0) readonly buffer PixelOf { int pixel_of[]; };
layout(binding = 1) readonly buffer Selected { int selected[]; };
layout(binding = 2) readonly buffer OutPos { int out_pos[]; };  // exclusive scan of selected
layout(binding = 3) readonly buffer Info { int info[]; };
layout(binding = 4) writeonly buffer Choose { int choose[]; };
layout(binding = 5) writeonly buffer Member { int member[]; };

void main() {
  const uint k = flat_index();
  const int m = info[kInfoValid];
  const int n = int(p.n);
  if (int(k) < m) {
    const int r = int(k);
    if (m > n) {
      if (selected[r] != 0) {
        choose[out_pos[r]] = pixel_of[r];
        member[pixel_of[r]] = 1;
      }
    } else {
      member[pixel_of[r]] = n / m + (r < n % m ? 1 : 0);
    }
  }
  if (int(k) < n && m <= n) choose[k] = m > 0 ? pixel_of[int(k) % m] : 0;
}
