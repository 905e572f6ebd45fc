// unpack_rgb, depth_to_metres, backproject and assemble_cloud against their references. These
// are exact operations (a copy, one multiplication, the same float expression): the device must
// match bit for bit, on odd image sizes and with holes in the depth.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "kernels/image_ops.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/depth_scene.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct ImageCase {
  int64_t h, w;
  std::string name() const { return std::to_string(h) + "x" + std::to_string(w); }
};

void PrintTo(const ImageCase& c, std::ostream* os) {
  *os << c.name();
}

class ImageOps : public DeviceTest, public ::testing::WithParamInterface<ImageCase> {};

TEST_P(ImageOps, UnpackRgbIsExact) {
  const ImageCase& c = GetParam();
  std::vector<uint8_t> hwc(3 * c.h * c.w);
  std::mt19937 rng(static_cast<uint32_t>(c.h * c.w));
  for (auto& b : hwc)
    b = static_cast<uint8_t>(rng());
  for (bool swap : {false, true}) {
    Graph g;
    g.output("rgb", add_unpack_rgb(g, "unpack", g.input("bytes", i32({packed_rgb_words(c.h, c.w)})),
                                   c.h, c.w, swap));
    Plan plan(ctx(), g);
    plan.set_input("bytes", pack_bytes(hwc));
    plan.run();
    expect_bit_exact("unpack_rgb_" + c.name() + (swap ? "_bgr" : "_rgb"), plan.output("rgb"),
                     unpack_rgb_reference(hwc, c.h * c.w, swap));
  }
}

TEST_P(ImageOps, DepthAndBackprojectionAreExact) {
  const ImageCase& c = GetParam();
  const DepthScene s = make_depth_scene(c.h, c.w, 11);
  const auto cam = camera_tensor(s.k, s.depth_scale);
  const std::vector<float> raw_u16(s.raw.begin(), s.raw.end());
  std::vector<float> raw_f = raw_u16;
  // Float depth may hold what a 16-bit image cannot: NaN, infinities, negative values. All of
  // them mean no measurement.
  const float specials[] = {NAN, INFINITY, -INFINITY, -5.0f};
  for (size_t i = 0; i < std::size(specials) && i < raw_f.size(); ++i)
    raw_f[(i * 7919) % raw_f.size()] = specials[i];
  for (DepthFormat format : {DepthFormat::kU16, DepthFormat::kF32}) {
    const bool u16 = format == DepthFormat::kU16;
    Graph g;
    TensorId raw =
        u16 ? g.input("raw", i32({packed_depth_words(c.h, c.w)})) : g.input("raw", f32({c.h, c.w}));
    TensorId camera = g.input("camera", f32({kCameraWords}));
    TensorId depth = add_depth_to_metres(g, "depth", raw, camera, c.h, c.w, format);
    g.output("depth", depth);
    g.output("xyz", add_backproject(g, "backproject", depth, camera));
    Plan plan(ctx(), g);
    if (u16)
      plan.set_input("raw", pack_u16(s.raw));
    else
      plan.set_input("raw", raw_f);
    plan.set_input("camera", cam);
    plan.run();
    const auto want_depth = depth_to_metres_reference(u16 ? raw_u16 : raw_f, cam);
    const std::string tag = c.name() + (u16 ? "_u16" : "_f32");
    expect_bit_exact("depth_to_metres_" + tag, plan.output("depth"), want_depth);
    expect_bit_exact("backproject_" + tag, plan.output("xyz"),
                     backproject_reference(want_depth, c.h, c.w, cam));
  }
}

TEST_P(ImageOps, AssembleCloudIsExact) {
  const ImageCase& c = GetParam();
  const int64_t p = c.h * c.w, n = 2 * p + 3;  // more points than pixels: repeats
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> xyz(3 * p), rgb(3 * p), nrm(3 * n);
  for (auto* v : {&xyz, &rgb, &nrm})
    for (float& x : *v)
      x = u(rng);
  std::vector<int32_t> choose(n);
  for (auto& q : choose)
    q = static_cast<int32_t>(rng() % p);
  Graph g;
  g.output("cloud", add_assemble_cloud(g, "assemble", g.input("xyz", f32({3, c.h, c.w})),
                                       g.input("rgb", f32({3, c.h, c.w})),
                                       g.input("nrm", f32({3, n})), g.input("choose", i32({n}))));
  Plan plan(ctx(), g);
  plan.set_input("xyz", xyz);
  plan.set_input("rgb", rgb);
  plan.set_input("nrm", nrm);
  plan.set_input("choose", choose);
  plan.run();
  expect_bit_exact("assemble_cloud_" + c.name(), plan.output("cloud"),
                   assemble_cloud_reference(xyz, rgb, nrm, choose));
}

INSTANTIATE_TEST_SUITE_P(table, ImageOps,
                         ::testing::Values(ImageCase{1, 1}, ImageCase{3, 5}, ImageCase{17, 29},
                                           ImageCase{48, 64}, ImageCase{60, 80}),
                         [](const auto& info) { return info.param.name(); });

TEST(Camera, RejectsBadIntrinsics) {
  const Intrinsics good{500, 500, 320, 240};
  EXPECT_NO_THROW(validate_camera(good, 1000));
  for (Intrinsics bad : {Intrinsics{0, 500, 320, 240}, Intrinsics{500, -1, 320, 240},
                         Intrinsics{NAN, 500, 320, 240}, Intrinsics{500, INFINITY, 320, 240},
                         Intrinsics{500, 500, NAN, 240}, Intrinsics{500, 500, 320, INFINITY}})
    EXPECT_THROW(validate_camera(bad, 1000), std::invalid_argument);
  EXPECT_THROW(validate_camera(good, 0), std::invalid_argument);
  EXPECT_THROW(validate_camera(good, NAN), std::invalid_argument);
  try {
    camera_tensor(Intrinsics{0, 500, 320, 240}, 1000);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pvn3d::test
