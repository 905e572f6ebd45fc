// Depth frames with what real RGB-D frames have and small synthetic ones lack, for the real-scale
// conformance cases of the data-dependent ops (knn_normals first): range up to 5 m, a floor and a
// slanted back wall, boxes, spheres and thin poles at 0.4-4 m (depth edges everywhere), isolated
// fragments (small patches floating metres in front of the wall, and "flying pixels" between a
// foreground edge and the background, as time-of-flight and stereo sensors produce), holes
// (scattered, clustered and a missing band), and Kinect-like quantisation: disparity steps that
// give whole regions the same depth, then millimetres (duplicate and quantised depths).
//
// Rendered by ray casting at any size with YCB-Video's intrinsics scaled to it; deterministic
// for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/camera.h"

namespace pvn3d::test {

struct RealDepthScene {
  int64_t height = 0, width = 0;
  kernels::Intrinsics k;
  float depth_scale = 1000.0f;  // raw units (mm) per metre
  std::vector<uint16_t> raw;    // [H, W], 0 where there is no measurement
  // Pixels of the isolated fragments and flying pixels: the hardest neighbour searches.
  std::vector<int32_t> isolated;
};

RealDepthScene make_real_depth_scene(int64_t height, int64_t width, uint32_t seed);

// The scene's point image [3, H, W] (row 0 = x), as depth_to_metres and backproject make it.
std::vector<float> real_scene_points(const RealDepthScene& s);

}  // namespace pvn3d::test
