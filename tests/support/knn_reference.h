// An exact kNN-normals reference for clouds too large for knn_normals_reference's brute force
// (a full 640 x 480 frame is ~300k points): a k-d tree (nanoflann) finds a radius that holds at
// least K neighbours, every point within it (with a margin for the tree's own float rounding) is
// ranked by the op's key, (float |p - q|^2 summed x, y, z without fusing, pixel index), and the
// first K go to the same double-precision PCA as the brute force (kernels::pca_normal). The
// result is the brute force's, neighbour for neighbour, ties included.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "kernels/knn_normals.h"

namespace pvn3d::test {

struct ExactNormals {
  std::vector<float> normals;                    // [3, Q]
  std::vector<std::vector<int64_t>> neighbours;  // per query: the K nearest pixels, nearest first
};

// Normals of `queries` (pixels of the [3, H, W] point image `xyz`, z > 0 valid) and their
// neighbours; the cloud is every valid pixel, or with options.sampled the valid queries with
// their repeats.
ExactNormals knn_normals_exact(std::span<const float> xyz, std::span<const int32_t> queries,
                               int64_t height, int64_t width,
                               const kernels::KnnNormalsOptions& options);

}  // namespace pvn3d::test
