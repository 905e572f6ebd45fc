// fill_depth (ip_basic multiscale, YCB) against a literal CPU transcription: a depth image with
// scattered holes, a missing patch, empty rows at the top of some columns (the top mask), depths
// in all three bands and beyond max_depth; odd sizes.
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// fill_multiscale, fill_morph, fill_median, fill_top and fill_bilateral.
#include <gtest/gtest.h>

#include "kernels/fill_depth.h"
#include "kernels/image_ops.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/depth_scene.h"
#include "tests/support/device_test.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct FillCase {
  int64_t h, w;
  double holes;
  std::string name() const {
    return "fill_depth_" + std::to_string(h) + "x" + std::to_string(w) + "_holes" +
           std::to_string(static_cast<int>(holes * 100));
  }
};

void PrintTo(const FillCase& c, std::ostream* os) {
  *os << c.name();
}

class FillConformance : public DeviceTest, public ::testing::WithParamInterface<FillCase> {};

TEST_P(FillConformance, MatchesReference) {
  const FillCase& c = GetParam();
  const DepthScene s = make_depth_scene(c.h, c.w, 41, c.holes);
  std::vector<float> depth(s.raw.size());
  for (size_t i = 0; i < depth.size(); ++i)
    depth[i] = s.raw[i] / s.depth_scale;
  // Bands: push the right third of the image to 1.5 m and a strip to 2.5 m and 3.5 m; leave the
  // top rows of every other column empty.
  for (int64_t y = 0; y < c.h; ++y)
    for (int64_t x = 0; x < c.w; ++x) {
      float& d = depth[y * c.w + x];
      if (d <= 0) continue;
      if (x > 2 * c.w / 3) d += 0.8f;
      if (y > c.h - 4) d += x % 2 ? 1.8f : 2.8f;
      if (y < 3 && x % 2 == 0) d = 0;
      if (y < c.h / 3 && x >= c.w / 4 && x < c.w / 2) d = 0;  // above the top of these columns
    }
  Graph g;
  g.output("filled", add_fill_depth(g, "fill", g.input("depth", f32({c.h, c.w}))));
  const auto got = run_graph(ctx(), g, {{"depth", depth}}, "filled");
  const auto want = fill_depth_reference(depth, c.h, c.w);
  PVN3D_EXPECT_CONFORMS(c.name(), got, want);
  int64_t before = 0, after = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    before += depth[i] > 1e-6f;
    after += want[i] > 1e-6f;
  }
  std::printf("[fill_depth] %s: %lld -> %lld pixels with depth\n", c.name().c_str(),
              static_cast<long long>(before), static_cast<long long>(after));
  if (c.holes > 0) {
    EXPECT_GT(after, before);
  }
  // The top mask keeps the empty top of the middle columns empty beyond what the first, unmasked
  // dilations (a cross of 7, a closing of 5) reach: 3 rows, 3 columns, 2 more for the closing.
  for (int64_t y = 0; y + 5 < c.h / 3; ++y)
    for (int64_t x = c.w / 4 + 5; x + 5 < c.w / 2; ++x)
      EXPECT_FALSE(want[y * c.w + x] > 1e-6f) << "row " << y << " column " << x;
}

INSTANTIATE_TEST_SUITE_P(table, FillConformance,
                         ::testing::Values(FillCase{60, 80, 0.1}, FillCase{17, 23, 0.3},
                                           FillCase{48, 64, 0.0}, FillCase{5, 3, 0.5}),
                         [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace pvn3d::test
