// resample_color and resample_depth (kernels/frame_resample.h) against their CPU references on
// frames of odd sizes, strides and layouts, smaller and larger than the model, wider and taller;
// depth must match bit for bit (a nearest pixel and one multiplication), colour within the
// conformance tolerance. Independently of those references: a frame of the model's size must give
// exactly unpack_rgb's and depth_to_metres' results, and a frame that is the model-size image
// replicated 2 x 2 (or padded by whole columns) must give the model-size image back exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "kernels/frame_resample.h"
#include "kernels/image_ops.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct ResampleCase {
  int64_t frame_w, frame_h, model_w, model_h;
  FramePixels color;
  int64_t color_pad;  // bytes added to every colour row
  FramePixels depth;
  int64_t depth_pad;  // bytes added to every depth row (a multiple of the value's size)
  std::string name() const {
    const char* names[] = {"rgb8", "bgr8", "rgba8", "bgra8", "u16", "f32"};
    return std::to_string(frame_w) + "x" + std::to_string(frame_h) + "_to_" +
           std::to_string(model_w) + "x" + std::to_string(model_h) + "_" +
           names[static_cast<int>(color)] + "_pad" + std::to_string(color_pad) + "_" +
           names[static_cast<int>(depth)] + "_pad" + std::to_string(depth_pad);
  }
};

void PrintTo(const ResampleCase& c, std::ostream* os) {
  *os << c.name();
}

FrameLayout layout_of(int64_t w, int64_t h, FramePixels p, int64_t pad) {
  return {w, h, w * bytes_per_pixel(p) + pad, p};
}

// A frame's bytes: random colour; depth in 0.3 - 2 m with holes, and for f32 the values that mean
// "no measurement" (NaN, infinities, negatives) sprinkled in.
std::vector<uint8_t> random_frame(const FrameLayout& f, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> bytes(static_cast<size_t>(f.bytes()));
  for (auto& b : bytes)
    b = static_cast<uint8_t>(rng());
  if (f.pixels == FramePixels::kDepthU16 || f.pixels == FramePixels::kDepthF32) {
    const float specials[] = {NAN, INFINITY, -INFINITY, -5.0f, 0.0f};
    for (int64_t y = 0; y < f.height; ++y)
      for (int64_t x = 0; x < f.width; ++x) {
        const size_t at = static_cast<size_t>(y * f.row_stride + x * bytes_per_pixel(f.pixels));
        const bool hole = rng() % 7 == 0;
        if (f.pixels == FramePixels::kDepthU16) {
          const uint16_t d = hole ? 0 : static_cast<uint16_t>(300 + rng() % 1700);
          std::memcpy(bytes.data() + at, &d, 2);
        } else {
          float d = static_cast<float>(300 + rng() % 1700) / 1000.0f;
          if (hole) d = specials[rng() % std::size(specials)];
          std::memcpy(bytes.data() + at, &d, 4);
        }
      }
  }
  return bytes;
}

struct Resampled {
  std::vector<float> rgb, metres;
};

Resampled run_resample(Context& ctx, const std::vector<uint8_t>& color, FrameLayout cl,
                       const std::vector<uint8_t>& depth, FrameLayout dl, int64_t mw, int64_t mh,
                       const std::array<float, kCameraWords>& camera, bool swap = false) {
  const FrameMapping m = frame_mapping(cl.width, cl.height, mw, mh);
  Graph g;
  const TensorId cf = g.input("color_frame", i32({static_cast<int64_t>((color.size() + 3) / 4)}));
  const TensorId df = g.input("depth_frame", i32({static_cast<int64_t>((depth.size() + 3) / 4)}));
  const TensorId cg = g.input("color_geometry", i32({kFrameWords}));
  const TensorId dg = g.input("depth_geometry", i32({kFrameWords}));
  const TensorId cam = g.input("camera", f32({kCameraWords}));
  g.output("rgb", add_resample_color(g, "color", cf, cg, mh, mw));
  g.output("metres", add_resample_depth(g, "depth", df, dg, cam, mh, mw));
  Plan plan(ctx, g);
  plan.set_input("color_frame", pack_bytes(color));
  plan.set_input("depth_frame", pack_bytes(depth));
  plan.set_input("color_geometry", frame_geometry_tensor(cl, m, swap));
  plan.set_input("depth_geometry", frame_geometry_tensor(dl, m, false));
  plan.set_input("camera", camera);
  plan.run();
  return {plan.output("rgb"), plan.output("metres")};
}

const std::array<float, kCameraWords> kCamera = camera_tensor({500, 510, 30, 20}, 1000.0f);

class FrameResample : public DeviceTest, public ::testing::WithParamInterface<ResampleCase> {};

TEST_P(FrameResample, MatchesTheReference) {
  const ResampleCase& c = GetParam();
  const FrameLayout cl = layout_of(c.frame_w, c.frame_h, c.color, c.color_pad);
  const FrameLayout dl = layout_of(c.frame_w, c.frame_h, c.depth, c.depth_pad);
  const auto color = random_frame(cl, 3);
  const auto depth = random_frame(dl, 5);
  const std::array<float, kCameraWords> camera =
      camera_tensor({500, 510, 30, 20}, c.depth == FramePixels::kDepthF32 ? 1.0f : 1000.0f);
  for (bool swap : {false, true}) {
    const Resampled r =
        run_resample(ctx(), color, cl, depth, dl, c.model_w, c.model_h, camera, swap);
    const FrameMapping m = frame_mapping(c.frame_w, c.frame_h, c.model_w, c.model_h);
    const auto cg = frame_geometry_tensor(cl, m, swap);
    PVN3D_EXPECT_CONFORMS("resample_color_" + c.name() + (swap ? "_swap" : ""), r.rgb,
                          resample_color_reference(color, cg, c.model_h, c.model_w));
    if (swap) continue;
    const auto dg = frame_geometry_tensor(dl, m, false);
    expect_bit_exact("resample_depth_" + c.name(), r.metres,
                     resample_depth_reference(depth, dg, camera, c.model_h, c.model_w));
  }
}

INSTANTIATE_TEST_SUITE_P(
    table, FrameResample,
    ::testing::Values(
        ResampleCase{64, 48, 64, 48, FramePixels::kRgb8, 0, FramePixels::kDepthU16, 0},
        ResampleCase{37, 23, 17, 13, FramePixels::kBgra8, 7, FramePixels::kDepthU16, 2},
        ResampleCase{13, 7, 40, 30, FramePixels::kRgba8, 0, FramePixels::kDepthF32, 4},
        ResampleCase{101, 203, 64, 48, FramePixels::kBgr8, 1, FramePixels::kDepthU16, 6},
        ResampleCase{1, 1, 3, 5, FramePixels::kRgb8, 3, FramePixels::kDepthF32, 0},
        ResampleCase{640, 480, 64, 48, FramePixels::kRgba8, 0, FramePixels::kDepthF32, 0},
        ResampleCase{1283, 719, 129, 97, FramePixels::kBgr8, 5, FramePixels::kDepthU16, 0},
        ResampleCase{1920, 1440, 160, 120, FramePixels::kBgra8, 64, FramePixels::kDepthU16, 128}),
    [](const auto& info) { return info.param.name(); });

// A frame of the model's size is the old path exactly: unpack_rgb's colours, depth_to_metres'
// depth (their own references, independent of the resampling code).
TEST_F(DeviceTest, AModelSizeFrameIsUnpackedExactly) {
  const int64_t w = 33, h = 17;
  const FrameLayout cl = layout_of(w, h, FramePixels::kRgb8, 0);
  const FrameLayout dl = layout_of(w, h, FramePixels::kDepthU16, 0);
  const auto color = random_frame(cl, 8);
  const auto depth = random_frame(dl, 9);
  const Resampled r = run_resample(ctx(), color, cl, depth, dl, w, h, kCamera);
  expect_bit_exact("resample_color_identity", r.rgb, unpack_rgb_reference(color, w * h, false));
  std::vector<float> raw(static_cast<size_t>(w * h));
  for (size_t i = 0; i < raw.size(); ++i) {
    uint16_t d = 0;
    std::memcpy(&d, depth.data() + 2 * i, 2);
    raw[i] = d;
  }
  expect_bit_exact("resample_depth_identity", r.metres, depth_to_metres_reference(raw, kCamera));
}

// Every pixel of a w x h image repeated 2 x 2 (the frame is 2w x 2h): the colour at each model
// pixel's centre is the mean of four copies of one pixel, the nearest depth one of the copies. So
// the original image comes back exactly, and the same holds for the original padded on the left
// and right by whole columns (the crop is centred).
TEST_F(DeviceTest, AReplicatedOrPaddedFrameGivesTheModelImageBack) {
  const int64_t w = 24, h = 18;
  const FrameLayout cl = layout_of(w, h, FramePixels::kRgb8, 0);
  const FrameLayout dl = layout_of(w, h, FramePixels::kDepthU16, 0);
  const auto color = random_frame(cl, 10);
  const auto depth = random_frame(dl, 11);
  const Resampled want = run_resample(ctx(), color, cl, depth, dl, w, h, kCamera);

  const FrameLayout cl2 = layout_of(2 * w, 2 * h, FramePixels::kRgb8, 0);
  const FrameLayout dl2 = layout_of(2 * w, 2 * h, FramePixels::kDepthU16, 0);
  std::vector<uint8_t> color2(static_cast<size_t>(cl2.bytes())),
      depth2(static_cast<size_t>(dl2.bytes()));
  for (int64_t y = 0; y < 2 * h; ++y)
    for (int64_t x = 0; x < 2 * w; ++x) {
      std::memcpy(&color2[static_cast<size_t>(y * cl2.row_stride + 3 * x)],
                  &color[static_cast<size_t>((y / 2) * cl.row_stride + 3 * (x / 2))], 3);
      std::memcpy(&depth2[static_cast<size_t>(y * dl2.row_stride + 2 * x)],
                  &depth[static_cast<size_t>((y / 2) * dl.row_stride + 2 * (x / 2))], 2);
    }
  const Resampled doubled = run_resample(ctx(), color2, cl2, depth2, dl2, w, h, kCamera);
  expect_bit_exact("resample_color_replicated_2x", doubled.rgb, want.rgb);
  expect_bit_exact("resample_depth_replicated_2x", doubled.metres, want.metres);

  const int64_t pad = 5;  // columns on each side
  const FrameLayout clp = layout_of(w + 2 * pad, h, FramePixels::kRgb8, 0);
  const FrameLayout dlp = layout_of(w + 2 * pad, h, FramePixels::kDepthU16, 0);
  std::vector<uint8_t> colorp(static_cast<size_t>(clp.bytes()), 255),
      depthp(static_cast<size_t>(dlp.bytes()), 7);
  for (int64_t y = 0; y < h; ++y) {
    std::memcpy(&colorp[static_cast<size_t>(y * clp.row_stride + 3 * pad)],
                &color[static_cast<size_t>(y * cl.row_stride)], static_cast<size_t>(3 * w));
    std::memcpy(&depthp[static_cast<size_t>(y * dlp.row_stride + 2 * pad)],
                &depth[static_cast<size_t>(y * dl.row_stride)], static_cast<size_t>(2 * w));
  }
  const Resampled padded = run_resample(ctx(), colorp, clp, depthp, dlp, w, h, kCamera);
  expect_bit_exact("resample_color_padded", padded.rgb, want.rgb);
  expect_bit_exact("resample_depth_padded", padded.metres, want.metres);
}

}  // namespace
}  // namespace pvn3d::test
