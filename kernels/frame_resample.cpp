#include "kernels/frame_resample.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "kernels/image_grid.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;

// Indices into the geometry tensor (shaders/include/frame_geometry.glsl).
enum Geo : size_t {
  kWidth = 0,
  kHeight = 1,
  kStride = 2,
  kPixelBytes = 3,
  kChannel0 = 4,
  kA = 7,
  kB = 8,
  kBx = 9,
  kBy = 10,
  kDepthF32 = 11,
};

struct SizePush {
  int32_t h, w;
  PVN3D_PUSH_FIELDS(SizePush, h, w)
};

void expect_side(int64_t v, int64_t max, const std::string& what) {
  if (v < 1 || v > max)
    throw std::invalid_argument(what + " = " + std::to_string(v) + " must be 1 to " +
                                std::to_string(max));
}

bool is_depth(FramePixels p) {
  return p == FramePixels::kDepthU16 || p == FramePixels::kDepthF32;
}

// The frame tensor [words] i32 and the geometry tensor [kFrameWords] i32.
void expect_frame_inputs(const TensorDesc& frame, const TensorDesc& geometry) {
  expect_dtype(frame, DType::kI32, "frame");
  expect_rank(frame, 1, "frame [words]");
  expect_count_fits(frame.shape[0], "frame");
  expect_desc(geometry, i32({kFrameWords}), "frame geometry");
}

// Floor division for a positive divisor.
int64_t floor_div(int64_t m, int64_t d) {
  return m >= 0 ? m / d : -((d - 1 - m) / d);
}

uint8_t byte_at(std::span<const uint8_t> frame, int64_t i) {
  return frame[static_cast<size_t>(i)];
}

}  // namespace

FrameMapping frame_mapping(int64_t frame_width, int64_t frame_height, int64_t model_width,
                           int64_t model_height) {
  expect_side(frame_width, kMaxFrameSide, "the frame's width");
  expect_side(frame_height, kMaxFrameSide, "the frame's height");
  expect_side(model_width, kMaxModelSide, "the model's width");
  expect_side(model_height, kMaxModelSide, "the model's height");
  FrameMapping m;
  // The side that limits the crop: Wf / Wm <= Hf / Hm keeps the whole width.
  if (frame_width * model_height <= frame_height * model_width) {
    m.a = frame_width;
    m.b = model_width;
  } else {
    m.a = frame_height;
    m.b = model_height;
  }
  const int64_t g = std::gcd(m.a, m.b);
  m.a /= g;
  m.b /= g;
  m.bx = m.b * frame_width - m.a * model_width;
  m.by = m.b * frame_height - m.a * model_height;
  return m;
}

Intrinsics model_intrinsics(const FrameMapping& m, const Intrinsics& frame) {
  // Exact for the identity mapping (a = b, bx = by = 0); double arithmetic otherwise.
  const double inv_s = static_cast<double>(m.b) / static_cast<double>(m.a);
  const double x0 = static_cast<double>(m.bx) / (2.0 * static_cast<double>(m.b));
  const double y0 = static_cast<double>(m.by) / (2.0 * static_cast<double>(m.b));
  Intrinsics k;
  k.fx = static_cast<float>(frame.fx * inv_s);
  k.fy = static_cast<float>(frame.fy * inv_s);
  k.cx = static_cast<float>((frame.cx + 0.5 - x0) * inv_s - 0.5);
  k.cy = static_cast<float>((frame.cy + 0.5 - y0) * inv_s - 0.5);
  return k;
}

int64_t bytes_per_pixel(FramePixels p) {
  switch (p) {
    case FramePixels::kRgb8:
    case FramePixels::kBgr8:
      return 3;
    case FramePixels::kRgba8:
    case FramePixels::kBgra8:
      return 4;
    case FramePixels::kDepthU16:
      return 2;
    case FramePixels::kDepthF32:
      return 4;
  }
  throw std::invalid_argument("unknown frame pixel layout " + std::to_string(static_cast<int>(p)));
}

int64_t FrameLayout::bytes() const {
  return (height - 1) * row_stride + width * bytes_per_pixel(pixels);
}

std::array<int32_t, kFrameWords> frame_geometry_tensor(const FrameLayout& f, const FrameMapping& m,
                                                       bool swap) {
  expect_side(f.width, kMaxFrameSide, "the frame's width");
  expect_side(f.height, kMaxFrameSide, "the frame's height");
  const int64_t bpp = bytes_per_pixel(f.pixels);
  if (f.row_stride < f.width * bpp)
    throw std::invalid_argument("the row stride (" + std::to_string(f.row_stride) +
                                " bytes) is shorter than a row of " + std::to_string(f.width) +
                                " pixels of " + std::to_string(bpp) + " bytes");
  if (is_depth(f.pixels) && f.row_stride % bpp != 0)
    throw std::invalid_argument("the depth row stride (" + std::to_string(f.row_stride) +
                                " bytes) is not a multiple of the " + std::to_string(bpp) +
                                "-byte depth value");
  if (f.bytes() > INT32_MAX)
    throw std::invalid_argument("the frame spans " + std::to_string(f.bytes()) +
                                " bytes, more than 2^31 - 1");
  std::array<int32_t, kFrameWords> g{};
  g[kWidth] = static_cast<int32_t>(f.width);
  g[kHeight] = static_cast<int32_t>(f.height);
  g[kStride] = static_cast<int32_t>(f.row_stride);
  g[kPixelBytes] = static_cast<int32_t>(bpp);
  // The byte of R, G and B within a pixel, in the model's channel order.
  const bool bgr_bytes = f.pixels == FramePixels::kBgr8 || f.pixels == FramePixels::kBgra8;
  for (int c = 0; c < 3; ++c) {
    const int rgb = swap ? 2 - c : c;  // the colour the model wants in channel c
    g[kChannel0 + static_cast<size_t>(c)] = bgr_bytes ? 2 - rgb : rgb;
  }
  g[kA] = static_cast<int32_t>(m.a);
  g[kB] = static_cast<int32_t>(m.b);
  g[kBx] = static_cast<int32_t>(m.bx);
  g[kBy] = static_cast<int32_t>(m.by);
  g[kDepthF32] = f.pixels == FramePixels::kDepthF32 ? 1 : 0;
  return g;
}

std::vector<TensorDesc> ResampleColorOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "frame, geometry");
  expect_frame_inputs(in[0], in[1]);
  expect_side(h_, kMaxModelSide, "the model's height");
  expect_side(w_, kMaxModelSide, "the model's width");
  return {f32({3, h_, w_})};
}

void ResampleColorOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  const SizePush push{static_cast<int32_t>(h_), static_cast<int32_t>(w_)};
  const Pipeline& pipe = rec.pipeline(shaders::resample_color, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, image_grid(Shape{1, h_, w_}, kLocal, rec.device().limits));
}

std::vector<TensorDesc> ResampleDepthOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "frame, geometry, camera");
  expect_frame_inputs(in[0], in[1]);
  expect_desc(in[2], f32({kCameraWords}), "camera");
  expect_side(h_, kMaxModelSide, "the model's height");
  expect_side(w_, kMaxModelSide, "the model's width");
  return {f32({h_, w_})};
}

void ResampleDepthOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  const SizePush push{static_cast<int32_t>(h_), static_cast<int32_t>(w_)};
  const Pipeline& pipe = rec.pipeline(shaders::resample_depth, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::write(out[0])};
  rec.dispatch(pipe, b, push, image_grid(Shape{1, h_, w_}, kLocal, rec.device().limits));
}

TensorId add_resample_color(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                            int64_t height, int64_t width) {
  return g.add1(name, std::make_shared<ResampleColorOp>(height, width), {frame, geometry});
}

TensorId add_resample_depth(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                            TensorId camera, int64_t height, int64_t width) {
  return g.add1(name, std::make_shared<ResampleDepthOp>(height, width), {frame, geometry, camera});
}

std::vector<float> resample_color_reference(std::span<const uint8_t> frame,
                                            std::span<const int32_t> geo, int64_t height,
                                            int64_t width) {
  const int64_t a = geo[kA], b = geo[kB];
  // Frame pixels around the centre of model pixel u along one axis, and the weight of the second.
  auto source = [&](int64_t base, int64_t u, int64_t size, int64_t& i0, int64_t& i1, float& t) {
    const int64_t m = base + a * (2 * u + 1) - b;
    const int64_t q = floor_div(m, 2 * b);
    i0 = i1 = std::clamp<int64_t>(q, 0, size - 1);
    t = 0;
    if (q >= 0 && q < size - 1) {
      i1 = q + 1;
      t = static_cast<float>(m - q * 2 * b) / static_cast<float>(2 * b);
    }
  };
  std::vector<float> out(static_cast<size_t>(3 * height * width));
  for (int64_t v = 0; v < height; ++v) {
    int64_t y0, y1;
    float ty;
    source(geo[kBy], v, geo[kHeight], y0, y1, ty);
    for (int64_t u = 0; u < width; ++u) {
      int64_t x0, x1;
      float tx;
      source(geo[kBx], u, geo[kWidth], x0, x1, tx);
      for (int64_t c = 0; c < 3; ++c) {
        const int64_t off = geo[kChannel0 + static_cast<size_t>(c)];
        auto at = [&](int64_t y, int64_t x) {
          return static_cast<float>(byte_at(frame, y * geo[kStride] + x * geo[kPixelBytes] + off));
        };
        const float upper = at(y0, x0) + tx * (at(y0, x1) - at(y0, x0));
        const float lower = at(y1, x0) + tx * (at(y1, x1) - at(y1, x0));
        out[static_cast<size_t>((c * height + v) * width + u)] = upper + ty * (lower - upper);
      }
    }
  }
  return out;
}

std::vector<float> resample_depth_reference(std::span<const uint8_t> frame,
                                            std::span<const int32_t> geo,
                                            std::span<const float> camera, int64_t height,
                                            int64_t width) {
  const int64_t a = geo[kA], b = geo[kB];
  auto nearest = [&](int64_t base, int64_t u, int64_t size) {
    return std::min((base + a * (2 * u + 1)) / (2 * b), size - 1);
  };
  const bool f32_depth = geo[kDepthF32] != 0;
  const float inv_scale = camera[7];  // kernels/camera.h: word 7 is 1 / depth scale
  std::vector<float> out(static_cast<size_t>(height * width));
  for (int64_t v = 0; v < height; ++v) {
    for (int64_t u = 0; u < width; ++u) {
      const int64_t x = nearest(geo[kBx], u, geo[kWidth]);
      const int64_t y = nearest(geo[kBy], v, geo[kHeight]);
      const size_t at = static_cast<size_t>(y * geo[kStride] + x * (f32_depth ? 4 : 2));
      float d = 0;
      if (f32_depth) {
        std::memcpy(&d, frame.data() + at, 4);
      } else {
        uint16_t raw = 0;
        std::memcpy(&raw, frame.data() + at, 2);
        d = static_cast<float>(raw);
      }
      const float z = d * inv_scale;
      out[static_cast<size_t>(v * width + u)] = d > 1e-6f && !std::isinf(d) ? z : 0.0f;
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
