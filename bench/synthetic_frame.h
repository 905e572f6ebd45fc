// One synthetic RGB-D frame for the benches: the five procedural objects of `pvn3d synth` on a
// textured table, rendered at any size with YCB-Video's K1 scaled to it. Deterministic.
#pragma once

#include <cstdint>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::bench {

struct SyntheticFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;     // H x W x 3
  std::vector<uint16_t> depth;  // H x W, units_per_metre per metre
  CameraIntrinsics k;
  float units_per_metre = 0;

  ColorImage rgb_view() const { return {width, height, rgb}; }
  DepthImage depth_view() const { return {width, height, depth}; }
};

SyntheticFrame render_synthetic_frame(int width, int height, uint64_t seed = 7);

}  // namespace pvn3d::bench
