// upsample_bilinear against upsample_bilinear_reference on a table (both corner conventions, to a
// size and by a scale, up and down, odd sizes, 1-pixel sides), and the coordinate conventions on
// ramps whose results are known by hand from PyTorch's definitions.
#include <gtest/gtest.h>

#include "kernels/upsample_bilinear.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"

namespace pvn3d::test {
namespace {

using kernels::UpsampleParams;

struct UpsampleCase {
  int64_t c, h, w;
  UpsampleParams p;
  std::string name() const {
    std::string s = "upsample_bilinear_" + std::to_string(c) + "x" + std::to_string(h) + "x" +
                    std::to_string(w);
    if (p.has_scale()) {
      auto f = [](double v) {
        std::string t = std::to_string(v);
        t.erase(t.find_last_not_of('0') + 1);
        if (t.back() == '.') t.pop_back();
        for (char& ch : t)
          if (ch == '.') ch = 'p';
        return t;
      };
      s += "_by_" + f(p.scale_h) + "x" + f(p.scale_w);
    } else {
      s += "_to_" + std::to_string(p.out_h) + "x" + std::to_string(p.out_w);
    }
    return s + (p.align_corners ? "_align" : "_noalign");
  }
};

void PrintTo(const UpsampleCase& c, std::ostream* os) {
  *os << c.name();
}

std::vector<UpsampleCase> cases() {
  std::vector<UpsampleCase> all;
  for (bool align : {false, true}) {
    all.push_back({1, 1, 1, UpsampleParams::to_size(1, 1, align)});
    all.push_back({3, 1, 1, UpsampleParams::to_size(6, 8, align)});    // the PSP's 1x1 stage
    all.push_back({4, 3, 3, UpsampleParams::to_size(60, 80, align)});  // 3x3 stage at full size
    all.push_back({5, 6, 6, UpsampleParams::to_size(7, 9, align)});
    all.push_back({2, 6, 8, UpsampleParams::by_scale(2, 2, align)});  // the decoder's x2
    all.push_back({3, 17, 13, UpsampleParams::by_scale(2, 2, align)});
    all.push_back({2, 5, 7, UpsampleParams::by_scale(1.5, 2.5, align)});
    all.push_back({2, 16, 20, UpsampleParams::to_size(5, 7, align)});  // downsampling
    all.push_back({2, 9, 1, UpsampleParams::to_size(4, 129, align)});
  }
  return all;
}

class UpsampleBilinearConformance : public DeviceTest,
                                    public ::testing::WithParamInterface<UpsampleCase> {};

TEST_P(UpsampleBilinearConformance, MatchesReference) {
  const UpsampleCase& c = GetParam();
  const auto x = random_uniform(c.c * c.h * c.w, c.name());
  Graph g;
  TensorId y = kernels::add_upsample_bilinear(g, "up", g.input("x", f32({c.c, c.h, c.w})), c.p);
  g.output("y", y);
  ASSERT_EQ(g.desc(y).shape, Shape({c.c, c.p.output_h(c.h), c.p.output_w(c.w)}));
  const auto got = run_graph(ctx(), g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS(c.name(), got, kernels::upsample_bilinear_reference(x, c.c, c.h, c.w, c.p));
}

INSTANTIATE_TEST_SUITE_P(table, UpsampleBilinearConformance, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name(); });

std::vector<float> run_row(Context& ctx, const std::vector<float>& row, const UpsampleParams& p) {
  Graph g;
  const int64_t w = static_cast<int64_t>(row.size());
  g.output("y", kernels::add_upsample_bilinear(g, "up", g.input("x", f32({1, 1, w})), p));
  return run_graph(ctx, g, {{"x", row}}, "y");
}

TEST_F(DeviceTest, UpsampleBilinearCornerConventionsOnARamp) {
  // [0, 1] to 4: align_corners=True samples 0, 1/3, 2/3, 1; False samples the pixel centres,
  // src = (dst + 0.5) / 2 - 0.5 = -0.25 (clamped to 0), 0.25, 0.75, 1.25 (past the last pixel).
  const auto align = run_row(ctx(), {0, 1}, UpsampleParams::to_size(1, 4, true));
  const auto centres = run_row(ctx(), {0, 1}, UpsampleParams::to_size(1, 4, false));
  const float want_align[] = {0, 1.0f / 3, 2.0f / 3, 1};
  const float want_centres[] = {0, 0.25f, 0.75f, 1};
  ASSERT_EQ(align.size(), 4u);
  ASSERT_EQ(centres.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(align[i], want_align[i], 1e-6) << i;
    EXPECT_NEAR(centres[i], want_centres[i], 1e-6) << i;
  }
}

TEST_F(DeviceTest, UpsampleBilinearScaleFactorSetsTheCoordinates) {
  // A ramp 0..4 by 1.5: 7 outputs. With the scale given, src = (dst + 0.5) / 1.5 - 0.5, so the
  // last output is 3.8333; asked for the size 7 instead, src = (dst + 0.5) * 5 / 7 - 0.5 and the
  // last output is clamped to 4.
  const std::vector<float> ramp = {0, 1, 2, 3, 4};
  const auto by_scale = run_row(ctx(), ramp, UpsampleParams::by_scale(1, 1.5, false));
  const auto to_size = run_row(ctx(), ramp, UpsampleParams::to_size(1, 7, false));
  ASSERT_EQ(by_scale.size(), 7u);
  ASSERT_EQ(to_size.size(), 7u);
  for (int d = 0; d < 7; ++d) {
    EXPECT_NEAR(by_scale[d], std::max((d + 0.5) / 1.5 - 0.5, 0.0), 1e-5) << d;
    EXPECT_NEAR(to_size[d], std::min(std::max((d + 0.5) * 5.0 / 7.0 - 0.5, 0.0), 4.0), 1e-5) << d;
  }
}

}  // namespace
}  // namespace pvn3d::test
