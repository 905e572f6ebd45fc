// Frames as apps have them (include/pvn3d/pose_estimator.h: ColorImage, DepthImage): every colour
// format, padded rows, float depth, and frames larger than the model's, wider ones cropped. Each
// variant is built on the host from the committed 64 x 48 frame (tests/data/frame_tiny) so that
// the model-size image the device brings it to is, by the mapping's arithmetic
// (kernels/frame_resample.h), exactly the original frame: pixels replicated k x k give the same
// bilinear and nearest samples, a margin outside the centred crop is never read, and the
// intrinsics are chosen so that the adjusted ones come out exact. So every variant must give
// exactly the poses of the packed RGB8 + u16 frame.
#include <gtest/gtest.h>

#include <cstring>

#include "host/io/image_io.h"
#include "pvn3d/pose_estimator.h"
#include "tests/support/device_test.h"
#include "tests/support/error_of.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

// Intrinsics for which k x k replication and a margin of m columns give exact float arithmetic:
// frame fx = k fx, cx = k (cx + 1/2) - 1/2 + m (kernels/frame_resample.h, model_intrinsics).
constexpr CameraIntrinsics kModelCamera{104.0f, 104.0f, 31.0f, 23.5f};

CameraIntrinsics frame_camera(int k, int margin) {
  return {kModelCamera.fx * k, kModelCamera.fy * k, (kModelCamera.cx + 0.5f) * k - 0.5f + margin,
          (kModelCamera.cy + 0.5f) * k - 0.5f};
}

// The tiny frame, every pixel replicated k x k, with `margin` columns of other content on both
// sides; colour in `format` with `color_pad` bytes after every row, depth as u16 or as floats of
// the same values (the same depth_scale then applies) with `depth_pad` values after every row.
struct BigFrame {
  int width = 0, height = 0;
  ColorFormat format = ColorFormat::kRgb8;
  size_t color_stride = 0, depth_stride = 0;
  std::vector<uint8_t> color;
  std::vector<uint16_t> depth16;
  std::vector<float> depth32;

  ColorImage color_view() const { return {width, height, color, format, color_stride}; }
  DepthImage depth_view() const {
    return depth32.empty() ? DepthImage{width, height, depth16, depth_stride}
                           : DepthImage::from_floats(width, height, depth32, depth_stride);
  }
};

BigFrame enlarge(const TinyFrame& f, int k, int margin, ColorFormat format, int color_pad,
                 bool float_depth, int depth_pad) {
  BigFrame b;
  b.width = f.rgb.width * k + 2 * margin;
  b.height = f.rgb.height * k;
  b.format = format;
  const bool alpha = format == ColorFormat::kRgba8 || format == ColorFormat::kBgra8;
  const bool bgr = format == ColorFormat::kBgr8 || format == ColorFormat::kBgra8;
  const size_t bpp = alpha ? 4 : 3;
  b.color_stride = b.width * bpp + static_cast<size_t>(color_pad);
  const size_t depth_row = static_cast<size_t>(b.width + depth_pad);
  b.depth_stride = depth_row * (float_depth ? 4 : 2);
  b.color.assign(b.color_stride * static_cast<size_t>(b.height), 0x5a);
  std::vector<float> depth(depth_row * static_cast<size_t>(b.height), 0);
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      uint8_t* px = b.color.data() + static_cast<size_t>(y) * b.color_stride + x * bpp;
      float& d = depth[static_cast<size_t>(y) * depth_row + static_cast<size_t>(x)];
      const int sx = x - margin;
      if (sx < 0 || sx >= f.rgb.width * k) {  // outside the crop: anything but the frame
        px[0] = 255, px[1] = 0, px[2] = 255;
        d = 777;
        continue;
      }
      const size_t src = static_cast<size_t>((y / k) * f.rgb.width + sx / k);
      const uint8_t* rgb = f.rgb.data.data() + 3 * src;
      px[0] = bgr ? rgb[2] : rgb[0];
      px[1] = rgb[1];
      px[2] = bgr ? rgb[0] : rgb[2];
      if (alpha) px[3] = 17;
      d = f.depth.data[src];
    }
  if (float_depth) {
    b.depth32 = depth;
  } else {
    for (float v : depth)
      b.depth16.push_back(static_cast<uint16_t>(v));
  }
  return b;
}

class EstimatorFrames : public DeviceTest {};

TEST_F(EstimatorFrames, EveryLayoutSizeAndCropGivesThePosesOfThePackedFrame) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make_tiny_estimator();
  const FrameResult want = est.estimate(f.rgb_view(), f.depth_view(), kModelCamera, f.scale());
  ASSERT_TRUE(want.usable) << want.reason;
  ASSERT_FALSE(want.objects.empty());
  struct Variant {
    const char* name;
    int k, margin;
    ColorFormat format;
    int color_pad;
    bool float_depth;
    int depth_pad;
  };
  const Variant variants[] = {
      {"BGRA8 and u16, padded rows", 1, 0, ColorFormat::kBgra8, 12, false, 3},
      {"BGR8 and float depth", 1, 0, ColorFormat::kBgr8, 0, true, 0},
      {"RGBA8 1920 x 1440 (30 x 30 per pixel)", 30, 0, ColorFormat::kRgba8, 0, false, 0},
      {"RGB8 2 x 2 with 16 columns cropped each side, float depth, padded rows", 2, 16,
       ColorFormat::kRgb8, 5, true, 7},
  };
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    const BigFrame b = enlarge(f, v.k, v.margin, v.format, v.color_pad, v.float_depth, v.depth_pad);
    const FrameResult got =
        est.estimate(b.color_view(), b.depth_view(), frame_camera(v.k, v.margin), f.scale());
    EXPECT_EQ(got.valid_points, want.valid_points);
    expect_same_poses(got, want);
  }
}

TEST_F(EstimatorFrames, BadLayoutsAreRefusedNamingTheImage) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make_tiny_estimator();
  auto message = [&](const ColorImage& c, const DepthImage& d) {
    return error_of([&] { est.estimate(c, d, f.k(), f.scale()); });
  };
  const std::vector<uint8_t> small(32 * 24 * 3);
  EXPECT_EQ(message({32, 24, small}, f.depth_view()),
            "the colour image is 32 x 24 but the depth image 64 x 48");
  EXPECT_EQ(message({64, 48, f.rgb.data, ColorFormat::kRgb8, 200}, f.depth_view()),
            "the colour image holds 9216 bytes; 64 x 48 RGB8 pixels with a row stride of 200 "
            "bytes need 9592");
  EXPECT_EQ(message({64, 48, f.rgb.data, ColorFormat::kRgb8, 150}, f.depth_view()),
            "the colour image: the row stride of 150 bytes is shorter than a row (64 RGB8 pixels, "
            "192 bytes)");
  EXPECT_EQ(message(f.rgb_view(), {64, 48, f.depth.data, 129}),
            "the depth image: the row stride of 129 bytes is not a multiple of the 2 bytes of a "
            "u16 value");
  const std::vector<float> floats(64 * 48, 1.0f);
  DepthImage both{64, 48, f.depth.data, 0, floats};
  EXPECT_EQ(message(f.rgb_view(), both),
            "the depth image has both u16 pixels and float values: give exactly one");
  EXPECT_EQ(message(f.rgb_view(), {64, 48, {}}),
            "the depth image is empty (neither u16 pixels nor float values)");
  EXPECT_EQ(message({0, 48, f.rgb.data}, f.depth_view()),
            "the colour image: width 0 must be 1 to 16384");
  EstimatorOptions small_frames = keep_all_poses();
  small_frames.max_frame_pixels = 1000;
  PoseEstimator limited = make_tiny_estimator(small_frames);
  EXPECT_EQ(error_of([&] { limited.estimate(f.rgb_view(), f.depth_view(), f.k(), f.scale()); }),
            "the frame is 64 x 48 = 3072 pixels, more than EstimatorOptions::max_frame_pixels = "
            "1000");
}

}  // namespace
}  // namespace pvn3d::test
