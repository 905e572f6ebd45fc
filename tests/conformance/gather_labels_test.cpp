// gather_labels (kernels/gather_labels.h) against its CPU reference on label images of odd sizes
// and strides, smaller and larger than the model, with labels past the classes (which become the
// background) and point indices outside the image. Independently of the reference: at the
// model's size the labels are the image's values at the indices, and an image repeated 2 x 2
// gives the labels of the original.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "kernels/frame_resample.h"
#include "kernels/gather_labels.h"
#include "kernels/image_ops.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

struct LabelCase {
  int64_t frame_w, frame_h, model_w, model_h, pad_bytes, classes, points;
  std::string name() const {
    return std::to_string(frame_w) + "x" + std::to_string(frame_h) + "_to_" +
           std::to_string(model_w) + "x" + std::to_string(model_h) + "_pad" +
           std::to_string(pad_bytes) + "_C" + std::to_string(classes) + "_N" +
           std::to_string(points);
  }
};

void PrintTo(const LabelCase& c, std::ostream* os) {
  *os << c.name();
}

FrameLayout label_layout(int64_t w, int64_t h, int64_t pad) {
  return {w, h, 2 * w + pad, FramePixels::kDepthU16};
}

// Labels 0 .. classes + 2 (some past the classes), a few 65535, padding bytes random too.
std::vector<uint8_t> random_labels(const FrameLayout& f, int64_t classes, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> bytes(static_cast<size_t>(f.bytes()));
  for (auto& b : bytes)
    b = static_cast<uint8_t>(rng());
  for (int64_t y = 0; y < f.height; ++y)
    for (int64_t x = 0; x < f.width; ++x) {
      const uint16_t v = rng() % 50 == 0
                             ? 65535
                             : static_cast<uint16_t>(rng() % static_cast<uint32_t>(classes + 3));
      std::memcpy(&bytes[static_cast<size_t>(y * f.row_stride + 2 * x)], &v, 2);
    }
  return bytes;
}

// Model pixels, and now and then an index outside [0, H W).
std::vector<int32_t> random_choose(int64_t n, int64_t pixels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<int32_t> c(static_cast<size_t>(n));
  for (auto& i : c)
    i = rng() % 31 == 0 ? static_cast<int32_t>(pixels + rng() % 5) -
                              (rng() % 2 ? 0 : 7 + 2 * static_cast<int32_t>(pixels))
                        : static_cast<int32_t>(rng() % static_cast<uint32_t>(pixels));
  return c;
}

std::vector<int32_t> run_gather(Context& ctx, const std::vector<uint8_t>& image,
                                const FrameLayout& f, const std::vector<int32_t>& choose,
                                int64_t mw, int64_t mh, int64_t classes) {
  Graph g;
  const TensorId frame =
      g.input("labels_frame", i32({static_cast<int64_t>((image.size() + 3) / 4)}));
  const TensorId geo = g.input("geometry", i32({kFrameWords}));
  const TensorId idx = g.input("choose", i32({static_cast<int64_t>(choose.size())}));
  g.output("labels", add_gather_labels(g, "gather", frame, geo, idx, mh, mw, classes));
  Plan plan(ctx, g);
  plan.set_input("labels_frame", pack_bytes(image));
  plan.set_input("geometry",
                 frame_geometry_tensor(f, frame_mapping(f.width, f.height, mw, mh), false));
  plan.set_input("choose", choose);
  plan.run();
  return output_i32(plan, "labels");
}

class GatherLabels : public DeviceTest, public ::testing::WithParamInterface<LabelCase> {};

TEST_P(GatherLabels, MatchesTheReference) {
  const LabelCase& c = GetParam();
  const FrameLayout f = label_layout(c.frame_w, c.frame_h, c.pad_bytes);
  const auto image = random_labels(f, c.classes, 3);
  const auto choose = random_choose(c.points, c.model_w * c.model_h, 5);
  const auto got = run_gather(ctx(), image, f, choose, c.model_w, c.model_h, c.classes);
  const auto geo =
      frame_geometry_tensor(f, frame_mapping(f.width, f.height, c.model_w, c.model_h), false);
  EXPECT_EQ(got, gather_labels_reference(image, geo, choose, c.model_h, c.model_w, c.classes))
      << c.name();
}

INSTANTIATE_TEST_SUITE_P(
    table, GatherLabels,
    ::testing::Values(LabelCase{64, 48, 64, 48, 0, 6, 512}, LabelCase{37, 23, 17, 13, 2, 5, 211},
                      LabelCase{13, 7, 40, 30, 4, 3, 1000}, LabelCase{101, 203, 64, 48, 6, 22, 777},
                      LabelCase{1, 1, 3, 5, 0, 2, 15}, LabelCase{640, 480, 160, 120, 0, 6, 1024},
                      LabelCase{1283, 719, 129, 97, 10, 22, 12288}),
    [](const auto& info) { return info.param.name(); });

// At the model's size the mapping is the identity: point n gets the value at pixel choose[n],
// or 0 past the classes or outside the image.
TEST_F(DeviceTest, AModelSizeLabelImageIsReadAtTheIndices) {
  const int64_t w = 33, h = 17, classes = 4;
  const FrameLayout f = label_layout(w, h, 6);
  const auto image = random_labels(f, classes, 8);
  const auto choose = random_choose(400, w * h, 9);
  const auto got = run_gather(ctx(), image, f, choose, w, h, classes);
  ASSERT_EQ(got.size(), choose.size());
  for (size_t i = 0; i < choose.size(); ++i) {
    int32_t want = 0;
    if (choose[i] >= 0 && choose[i] < w * h) {
      uint16_t v = 0;
      std::memcpy(
          &v, &image[static_cast<size_t>((choose[i] / w) * f.row_stride + 2 * (choose[i] % w))], 2);
      want = v < classes ? v : 0;
    }
    EXPECT_EQ(got[i], want) << "point " << i << " at pixel " << choose[i];
  }
}

// A label image repeated 2 x 2 (2w x 2h): each model pixel's nearest frame pixel is one of the
// four copies of its own pixel, so the labels are those of the original image.
TEST_F(DeviceTest, AReplicatedLabelImageGivesTheOriginalsLabels) {
  const int64_t w = 24, h = 18, classes = 7;
  const FrameLayout f = label_layout(w, h, 0);
  const auto image = random_labels(f, classes, 10);
  const auto choose = random_choose(300, w * h, 11);
  const auto want = run_gather(ctx(), image, f, choose, w, h, classes);
  const FrameLayout f2 = label_layout(2 * w, 2 * h, 0);
  std::vector<uint8_t> image2(static_cast<size_t>(f2.bytes()));
  for (int64_t y = 0; y < 2 * h; ++y)
    for (int64_t x = 0; x < 2 * w; ++x)
      std::memcpy(&image2[static_cast<size_t>(y * f2.row_stride + 2 * x)],
                  &image[static_cast<size_t>((y / 2) * f.row_stride + 2 * (x / 2))], 2);
  EXPECT_EQ(run_gather(ctx(), image2, f2, choose, w, h, classes), want);
}

}  // namespace
}  // namespace pvn3d::test
