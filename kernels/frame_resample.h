// The camera frame brought to the model's size on the device: the largest centred crop with the
// model's aspect ratio, scaled to the model's width x height.
//
//   resample_color  frame bytes (RGB8, BGR8, RGBA8 or BGRA8, any row stride, packed four to a u32
//                   word) -> [3, H, W] f32, 0-255, in the model's channel order; bilinear
//   resample_depth  frame depth (u16 or f32, any row stride) + camera -> [H, W] metres, 0 where
//                   there is no measurement (raw <= 1e-6, NaN, infinite); nearest, so that no
//                   depth between an object and its background is invented
//
// Both read the frame's layout from a geometry tensor ([kFrameWords] i32, frame_geometry_tensor())
// that the host writes per frame, so one recorded graph takes frames of any size up to the frame
// tensor's capacity; the dispatch is over the model's pixels only.
//
// The mapping (exact in integers). With a frame of Wf x Hf and a model of Wm x Hm, the scale is
// s = a / b source pixels per model pixel, a / b = min(Wf / Wm, Hf / Hm) (a, b integers), and the
// crop starts at x0 = (Wf - s Wm) / 2, y0 = (Hf - s Hm) / 2. Model pixel (u, v)'s centre lies at
// source coordinates (pixel centres at integers, as OpenCV's intrinsics count)
//   x(u) = x0 + s (u + 1/2) - 1/2 = (bx + a (2u + 1)) / (2b) - 1/2,   bx = b Wf - a Wm >= 0,
//   y(v) = (by + a (2v + 1)) / (2b) - 1/2,                            by = b Hf - a Hm >= 0.
// Colour is bilinear at (x, y), clamped to the frame's edge pixels; depth is the pixel nearest to
// it, floor(x + 1/2) = floor((bx + a (2u + 1)) / (2b)). The model's intrinsics follow from
// u = (x + 1/2 - x0) / s - 1/2: fx' = fx / s, fy' = fy / s, cx' = (cx + 1/2 - x0) / s - 1/2,
// cy' = (cy + 1/2 - y0) / s - 1/2 (model_intrinsics()). A frame of the model's size maps
// pixel to pixel: the same values as unpack_rgb and depth_to_metres.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kernels/camera.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

// The largest frame side the mapping handles in 32-bit integer arithmetic.
constexpr int64_t kMaxFrameSide = 16384;
constexpr int64_t kMaxModelSide = 4096;

struct FrameMapping {
  int64_t a = 1, b = 1;    // scale s = a / b source pixels per model pixel, gcd(a, b) = 1
  int64_t bx = 0, by = 0;  // b Wf - a Wm, b Hf - a Hm (2b times the crop's offset)
};

// Throws std::invalid_argument naming the size when a side is not in 1 .. kMaxFrameSide
// (kMaxModelSide for the model).
FrameMapping frame_mapping(int64_t frame_width, int64_t frame_height, int64_t model_width,
                           int64_t model_height);
// The intrinsics of the model-size image (see above), from the frame's.
Intrinsics model_intrinsics(const FrameMapping& m, const Intrinsics& frame);

enum class FramePixels : int32_t {
  kRgb8 = 0,
  kBgr8 = 1,
  kRgba8 = 2,
  kBgra8 = 3,
  kDepthU16 = 4,
  kDepthF32 = 5,
};
int64_t bytes_per_pixel(FramePixels p);

// One frame as it lies in memory: `height` rows of `width` pixels, `row_stride` bytes apart.
struct FrameLayout {
  int64_t width = 0, height = 0;
  int64_t row_stride = 0;
  FramePixels pixels = FramePixels::kRgb8;
  // Bytes the frame spans: (height - 1) * row_stride + width * bytes per pixel.
  int64_t bytes() const;
};

// The geometry tensor: [kFrameWords] i32 (shaders/include/frame_geometry.glsl has the indices).
constexpr int kFrameWords = 16;
// Throws std::invalid_argument naming the problem: a side out of range, a row stride shorter
// than a row or not a multiple of the pixel's size (for depth), colour pixels for depth or the
// reverse. `swap` gives the model BGR channel order.
std::array<int32_t, kFrameWords> frame_geometry_tensor(const FrameLayout& frame,
                                                       const FrameMapping& mapping, bool swap);

class ResampleColorOp : public Op {
 public:
  ResampleColorOp(int64_t height, int64_t width) : h_(height), w_(width) {}
  std::string type() const override { return "resample_color"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t h_, w_;
};

class ResampleDepthOp : public Op {
 public:
  ResampleDepthOp(int64_t height, int64_t width) : h_(height), w_(width) {}
  std::string type() const override { return "resample_depth"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t h_, w_;
};

// `frame`: [words] i32, the frame's bytes (at most 4 x words); `geometry`: [kFrameWords] i32;
// `camera`: kernels/camera.h's (its depth scale applies). Outputs [3, H, W] and [H, W] f32.
TensorId add_resample_color(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                            int64_t height, int64_t width);
TensorId add_resample_depth(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                            TensorId camera, int64_t height, int64_t width);

// CPU references: the frame's bytes as the device sees them.
std::vector<float> resample_color_reference(std::span<const uint8_t> frame,
                                            std::span<const int32_t> geometry, int64_t height,
                                            int64_t width);
std::vector<float> resample_depth_reference(std::span<const uint8_t> frame,
                                            std::span<const int32_t> geometry,
                                            std::span<const float> camera, int64_t height,
                                            int64_t width);

}  // namespace pvn3d::kernels
