// The per-pixel preprocessing ops, from the uploaded frame to the point image:
//   unpack_rgb       H x W x 3 u8 bytes (packed four to an i32 word) -> [3, H, W] f32, 0-255,
//                    in the model's channel order
//   depth_to_metres  raw depth (u16 packed two to an i32 word, or f32) + camera -> [H, W] metres,
//                    0 where raw <= 1e-6
//   backproject      [H, W] metres + camera -> [3, H, W] points, zeros where the depth is 0
//   assemble_cloud   point image, rgb image, normals [3, N], choose [N] -> [9, N] cloud (xyz,
//                    rgb, normals: PVN3D's cld_rgb_nrm, channel-major)
// The camera tensor is kernels/camera.h's.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "kernels/camera.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

class UnpackRgbOp : public Op {
 public:
  UnpackRgbOp(int64_t height, int64_t width, bool swap) : h_(height), w_(width), swap_(swap) {}
  std::string type() const override { return "unpack_rgb"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t h_, w_;
  bool swap_;
};

enum class DepthFormat { kU16, kF32 };

class DepthToMetresOp : public Op {
 public:
  DepthToMetresOp(int64_t height, int64_t width, DepthFormat format)
      : h_(height), w_(width), format_(format) {}
  std::string type() const override { return "depth_to_metres"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t h_, w_;
  DepthFormat format_;
};

class BackprojectOp : public Op {
 public:
  std::string type() const override { return "backproject"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

class AssembleCloudOp : public Op {
 public:
  std::string type() const override { return "assemble_cloud"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

// Words of a packed upload: ceil(3 H W / 4) for rgb, ceil(H W / 2) for u16 depth.
int64_t packed_rgb_words(int64_t height, int64_t width);
int64_t packed_depth_words(int64_t height, int64_t width);
// Packs bytes / u16 values into i32 words the way the shaders unpack them (little-endian).
std::vector<int32_t> pack_bytes(std::span<const uint8_t> bytes);
std::vector<int32_t> pack_u16(std::span<const uint16_t> values);

TensorId add_unpack_rgb(Graph& g, const std::string& name, TensorId packed, int64_t height,
                        int64_t width, bool swap_channels);
TensorId add_depth_to_metres(Graph& g, const std::string& name, TensorId raw, TensorId camera,
                             int64_t height, int64_t width, DepthFormat format);
TensorId add_backproject(Graph& g, const std::string& name, TensorId depth, TensorId camera);
TensorId add_assemble_cloud(Graph& g, const std::string& name, TensorId xyz, TensorId rgb,
                            TensorId normals, TensorId choose);

// CPU references.
std::vector<float> unpack_rgb_reference(std::span<const uint8_t> hwc, int64_t pixels, bool swap);
std::vector<float> depth_to_metres_reference(std::span<const float> raw,
                                             std::span<const float> camera);
std::vector<float> backproject_reference(std::span<const float> depth, int64_t height,
                                         int64_t width, std::span<const float> camera);
std::vector<float> assemble_cloud_reference(std::span<const float> xyz, std::span<const float> rgb,
                                            std::span<const float> normals,
                                            std::span<const int32_t> choose);

}  // namespace pvn3d::kernels
