#include "kernels/image_ops.h"

#include <array>
#include <cmath>

#include <cstring>
#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

// unpack_rgb and depth_to_metres: one invocation per pixel.
struct PixelsPush {
  uint32_t pixels;
  PVN3D_PUSH_FIELDS(PixelsPush, pixels)
};

void expect_camera(const TensorDesc& d) {
  expect_desc(d, f32({kCameraWords}), "camera");
}

// [3, H, W] or [H, W] f32: the image's H and W.
std::pair<int64_t, int64_t> image_hw(const TensorDesc& d, int64_t channels, const char* what) {
  expect_dtype(d, DType::kF32, what);
  const size_t rank = channels ? 3 : 2;
  if (d.shape.rank() != rank || (channels && d.shape[0] != channels))
    throw std::invalid_argument(std::string(what) + " must be " +
                                (channels ? "[" + std::to_string(channels) + ", H, W]" : "[H, W]") +
                                ", got " + d.str());
  expect_count_fits(d.shape.numel(), what);
  return {d.shape[rank - 2], d.shape[rank - 1]};
}

}  // namespace

int64_t packed_rgb_words(int64_t height, int64_t width) {
  return (3 * height * width + 3) / 4;
}
int64_t packed_depth_words(int64_t height, int64_t width) {
  return (height * width + 1) / 2;
}

std::vector<int32_t> pack_bytes(std::span<const uint8_t> bytes) {
  std::vector<int32_t> words((bytes.size() + 3) / 4, 0);
  std::memcpy(words.data(), bytes.data(), bytes.size());  // little-endian host, as Vulkan
  return words;
}

std::vector<int32_t> pack_u16(std::span<const uint16_t> values) {
  std::vector<int32_t> words((values.size() + 1) / 2, 0);
  std::memcpy(words.data(), values.data(), values.size_bytes());
  return words;
}

std::vector<TensorDesc> UnpackRgbOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "packed rgb");
  expect_desc(in[0], i32({packed_rgb_words(h_, w_)}), "packed rgb");
  return {f32({3, h_, w_})};
}

void UnpackRgbOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const PixelsPush push{static_cast<uint32_t>(h_ * w_)};
  const Pipeline& pipe =
      rec.pipeline(shaders::unpack_rgb, SpecConstants().set(0, kLocal).set_bool(1, swap_));
  const Binding b[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.pixels, kLocal, rec.device().limits));
}

std::vector<TensorDesc> DepthToMetresOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "raw depth, camera");
  if (format_ == DepthFormat::kU16)
    expect_desc(in[0], i32({packed_depth_words(h_, w_)}), "raw depth (u16, packed)");
  else
    expect_desc(in[0], f32({h_, w_}), "raw depth (f32)");
  expect_camera(in[1]);
  return {f32({h_, w_})};
}

void DepthToMetresOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  const PixelsPush push{static_cast<uint32_t>(h_ * w_)};
  const Pipeline& pipe =
      rec.pipeline(shaders::depth_to_metres,
                   SpecConstants().set(0, kLocal).set_bool(1, format_ == DepthFormat::kU16));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.pixels, kLocal, rec.device().limits));
}

std::vector<TensorDesc> BackprojectOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "depth, camera");
  const auto [h, w] = image_hw(in[0], 0, "depth");
  expect_camera(in[1]);
  return {f32({3, h, w})};
}

void BackprojectOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                           const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t width, pixels;
    PVN3D_PUSH_FIELDS(Push, width, pixels)
  } push{static_cast<uint32_t>(in[0].desc.shape[1]),
         static_cast<uint32_t>(in[0].desc.shape.numel())};
  const Pipeline& pipe = rec.pipeline(shaders::backproject, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.pixels, kLocal, rec.device().limits));
}

std::vector<TensorDesc> AssembleCloudOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 4, "xyz, rgb, normals, choose");
  const auto [h, w] = image_hw(in[0], 3, "xyz");
  expect_desc(in[1], f32({3, h, w}), "rgb");
  expect_dtype(in[3], DType::kI32, "choose");
  expect_rank(in[3], 1, "choose [N]");
  expect_desc(in[2], f32({3, in[3].shape[0]}), "normals");
  return {f32({9, in[3].shape[0]})};
}

void AssembleCloudOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t pixels, n;
    PVN3D_PUSH_FIELDS(Push, pixels, n)
  } push{static_cast<uint32_t>(in[0].desc.shape.numel_from(1)),
         static_cast<uint32_t>(in[3].desc.shape[0])};
  const Pipeline& pipe = rec.pipeline(shaders::assemble_cloud, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::read(in[3]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.n, kLocal, rec.device().limits));
}

TensorId add_unpack_rgb(Graph& g, const std::string& name, TensorId packed, int64_t height,
                        int64_t width, bool swap_channels) {
  return g.add1(name, std::make_shared<UnpackRgbOp>(height, width, swap_channels), {packed});
}
TensorId add_depth_to_metres(Graph& g, const std::string& name, TensorId raw, TensorId camera,
                             int64_t height, int64_t width, DepthFormat format) {
  return g.add1(name, std::make_shared<DepthToMetresOp>(height, width, format), {raw, camera});
}
TensorId add_backproject(Graph& g, const std::string& name, TensorId depth, TensorId camera) {
  return g.add1(name, std::make_shared<BackprojectOp>(), {depth, camera});
}
TensorId add_assemble_cloud(Graph& g, const std::string& name, TensorId xyz, TensorId rgb,
                            TensorId normals, TensorId choose) {
  return g.add1(name, std::make_shared<AssembleCloudOp>(), {xyz, rgb, normals, choose});
}

std::vector<float> unpack_rgb_reference(std::span<const uint8_t> hwc, int64_t pixels, bool swap) {
  std::vector<float> out(3 * pixels);
  for (int64_t i = 0; i < pixels; ++i)
    for (int c = 0; c < 3; ++c)
      out[c * pixels + i] = hwc[3 * i + (swap ? 2 - c : c)];
  return out;
}

std::vector<float> depth_to_metres_reference(std::span<const float> raw,
                                             std::span<const float> camera) {
  std::vector<float> out(raw.size());
  for (size_t i = 0; i < raw.size(); ++i)
    out[i] = raw[i] > 1e-6f && !std::isinf(raw[i]) ? raw[i] * camera[7] : 0.0f;
  return out;
}

std::vector<float> backproject_reference(std::span<const float> depth, int64_t height,
                                         int64_t width, std::span<const float> camera) {
  const int64_t pixels = height * width;
  std::vector<float> out(3 * pixels, 0.0f);
  for (int64_t i = 0; i < pixels; ++i) {
    const float z = depth[i];
    if (!(z > 0)) continue;
    out[i] = (static_cast<float>(i % width) - camera[2]) * z * camera[4];
    out[pixels + i] = (static_cast<float>(i / width) - camera[3]) * z * camera[5];
    out[2 * pixels + i] = z;
  }
  return out;
}

std::vector<float> assemble_cloud_reference(std::span<const float> xyz, std::span<const float> rgb,
                                            std::span<const float> normals,
                                            std::span<const int32_t> choose) {
  const int64_t pixels = static_cast<int64_t>(xyz.size() / 3);
  const int64_t n = static_cast<int64_t>(choose.size());
  std::vector<float> out(9 * n);
  for (int64_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      out[c * n + i] = xyz[c * pixels + choose[i]];
      out[(3 + c) * n + i] = rgb[c * pixels + choose[i]];
      out[(6 + c) * n + i] = normals[c * n + i];
    }
  return out;
}

}  // namespace pvn3d::kernels
