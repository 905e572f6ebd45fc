#include "host/estimator/frame_layouts.h"

#include <stdexcept>
#include <string>

namespace pvn3d {

namespace {

using kernels::FrameLayout;
using kernels::FramePixels;

const char* format_name(FramePixels p) {
  switch (p) {
    case FramePixels::kRgb8:
      return "RGB8";
    case FramePixels::kBgr8:
      return "BGR8";
    case FramePixels::kRgba8:
      return "RGBA8";
    case FramePixels::kBgra8:
      return "BGRA8";
    case FramePixels::kDepthU16:
      return "u16";
    case FramePixels::kDepthF32:
      return "f32";
  }
  return "?";
}

FrameLayout layout(int width, int height, FramePixels pixels, size_t row_stride, const char* what) {
  for (const auto& [side, name] : {std::pair{width, "width"}, std::pair{height, "height"}})
    if (side < 1 || side > kernels::kMaxFrameSide)
      throw std::invalid_argument(std::string(what) + ": " + name + " " + std::to_string(side) +
                                  " must be 1 to " + std::to_string(kernels::kMaxFrameSide));
  FrameLayout f;
  f.width = width;
  f.height = height;
  f.pixels = pixels;
  const int64_t row = width * kernels::bytes_per_pixel(pixels);
  if (row_stride != 0 && row_stride < static_cast<size_t>(row))
    throw std::invalid_argument(std::string(what) + ": the row stride of " +
                                std::to_string(row_stride) + " bytes is shorter than a row (" +
                                std::to_string(width) + " " + format_name(pixels) + " pixels, " +
                                std::to_string(row) + " bytes)");
  if (row_stride > static_cast<size_t>(INT32_MAX))
    throw std::invalid_argument(std::string(what) + ": the row stride of " +
                                std::to_string(row_stride) + " bytes is too large");
  f.row_stride = row_stride ? static_cast<int64_t>(row_stride) : row;
  const int64_t bpp = kernels::bytes_per_pixel(pixels);
  if ((pixels == FramePixels::kDepthU16 || pixels == FramePixels::kDepthF32) &&
      f.row_stride % bpp != 0)
    throw std::invalid_argument(std::string(what) + ": the row stride of " +
                                std::to_string(f.row_stride) + " bytes is not a multiple of the " +
                                std::to_string(bpp) + " bytes of a " + format_name(pixels) +
                                " value");
  return f;
}

void expect_holds(size_t bytes, const FrameLayout& f, const char* what) {
  if (bytes < static_cast<size_t>(f.bytes()))
    throw std::invalid_argument(std::string(what) + " holds " + std::to_string(bytes) + " bytes; " +
                                std::to_string(f.width) + " x " + std::to_string(f.height) + " " +
                                format_name(f.pixels) + " pixels with a row stride of " +
                                std::to_string(f.row_stride) + " bytes need " +
                                std::to_string(f.bytes()));
}

}  // namespace

FrameLayout color_layout(int width, int height, ColorFormat format, size_t row_stride) {
  FramePixels p = FramePixels::kRgb8;
  switch (format) {
    case ColorFormat::kRgb8:
      p = FramePixels::kRgb8;
      break;
    case ColorFormat::kBgr8:
      p = FramePixels::kBgr8;
      break;
    case ColorFormat::kRgba8:
      p = FramePixels::kRgba8;
      break;
    case ColorFormat::kBgra8:
      p = FramePixels::kBgra8;
      break;
    default:
      throw std::invalid_argument("the colour image: unknown ColorFormat " +
                                  std::to_string(static_cast<int>(format)));
  }
  return layout(width, height, p, row_stride, "the colour image");
}

FrameLayout depth_layout(int width, int height, DepthType type, size_t row_stride) {
  if (type != DepthType::kU16 && type != DepthType::kF32)
    throw std::invalid_argument("the depth image: unknown DepthType " +
                                std::to_string(static_cast<int>(type)));
  return layout(width, height,
                type == DepthType::kU16 ? FramePixels::kDepthU16 : FramePixels::kDepthF32,
                row_stride, "the depth image");
}

FrameLayout color_layout(const ColorImage& image) {
  const FrameLayout f = color_layout(image.width, image.height, image.format, image.row_stride);
  expect_holds(image.pixels.size(), f, "the colour image");
  return f;
}

FrameLayout depth_layout(const DepthImage& image) {
  if (!image.pixels.empty() && !image.values.empty())
    throw std::invalid_argument(
        "the depth image has both u16 pixels and float values: give exactly one");
  if (image.pixels.empty() && image.values.empty())
    throw std::invalid_argument("the depth image is empty (neither u16 pixels nor float values)");
  const FrameLayout f = depth_layout(image.width, image.height, image.type(), image.row_stride);
  expect_holds(
      image.type() == DepthType::kU16 ? image.pixels.size_bytes() : image.values.size_bytes(), f,
      "the depth image");
  return f;
}

FrameLayout label_layout(const LabelImage& image, int classes) {
  if (image.pixels.empty()) throw std::invalid_argument("the label image is empty");
  const FrameLayout f = layout(image.width, image.height, FramePixels::kDepthU16, image.row_stride,
                               "the label image");
  expect_holds(image.pixels.size_bytes(), f, "the label image");
  const size_t stride = static_cast<size_t>(f.row_stride) / 2;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint16_t v = image.pixels[static_cast<size_t>(y) * stride + static_cast<size_t>(x)];
      if (v >= classes)
        throw std::invalid_argument("the label image: pixel (" + std::to_string(x) + ", " +
                                    std::to_string(y) + ") is class " + std::to_string(v) +
                                    ", the model has classes 0 to " + std::to_string(classes - 1));
    }
  return f;
}

}  // namespace pvn3d
