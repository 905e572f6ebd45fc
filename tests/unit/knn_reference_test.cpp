// The exact k-d tree reference of knn_normals (tests/support/knn_reference.h) against the brute
// force (kernels::knn_normals_reference) on a small real-like frame, both clouds: the same
// normals, bit for bit, so the real-scale conformance cases compare the device with the brute
// force's result without paying for it. A quantised frame has many equal distances: ties are
// broken by pixel in both.
#include <gtest/gtest.h>

#include "kernels/knn_normals.h"
#include "kernels/sample_points.h"
#include "tests/support/knn_reference.h"
#include "tests/support/real_depth_scene.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

TEST(KnnReference, KdTreeEqualsTheBruteForce) {
  const RealDepthScene s = make_real_depth_scene(72, 96, 4);
  const auto xyz = real_scene_points(s);
  const int64_t h = 72, w = 96;
  const auto sample = sample_points_reference(xyz, random_sample_order(h * w, 1), 1500, 0);
  const std::vector<int32_t> every = all_pixels(h * w);
  for (const auto& [queries, sampled] :
       {std::pair{every, false}, std::pair{sample.choose, false}, std::pair{sample.choose, true}}) {
    const KnnNormalsOptions opt{.sampled = sampled};
    const auto brute = knn_normals_reference(xyz, queries, h, w, opt);
    const ExactNormals tree = knn_normals_exact(xyz, queries, h, w, opt);
    ASSERT_EQ(tree.normals.size(), brute.size());
    int64_t differ = 0;
    for (size_t i = 0; i < brute.size(); ++i)
      differ += tree.normals[i] != brute[i];
    EXPECT_EQ(differ, 0) << (sampled ? "sampled" : "full") << " cloud, " << queries.size()
                         << " queries";
  }
}

}  // namespace
}  // namespace pvn3d::test
