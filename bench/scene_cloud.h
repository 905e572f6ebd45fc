// A synthetic RGB-D frame's point cloud for the benchmarks: the geometry of a real frame matters to
// ball query (how far a scan runs before it has nsample hits) and a uniform random box does not
// have it.
#pragma once

#include <cstdint>
#include <vector>

namespace pvn3d::bench {

// A 640 x 480 depth image of a tabletop (a plane 0.7 m to 1.3 m from the camera, receding towards
// the top of the image) with five spheres of 4-9 cm radius on it, back-projected with the YCB-Video
// intrinsics K1 (docs/pvn3d-notes.md 3.1), then `n` pixels drawn without replacement and kept in
// raster order, as the dataset code samples (docs/pvn3d-notes.md 3.5). Returns 3 x n, metres,
// deterministic.
std::vector<float> scene_cloud(int64_t n, uint32_t seed = 1);

}  // namespace pvn3d::bench
