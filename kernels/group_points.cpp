#include "kernels/group_points.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

}  // namespace

GroupPointsOp::GroupPointsOp(int64_t offset, int64_t nsample) : offset_(offset), nsample_(nsample) {
  if (offset < 0 || nsample < 1)
    throw std::invalid_argument("group_points needs offset >= 0 and nsample >= 1, got offset " +
                                std::to_string(offset) + ", nsample " + std::to_string(nsample));
}

std::vector<TensorDesc> GroupPointsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 4, "xyz, features, centres, idx");
  expect_xyz(in[0], "input xyz");
  expect_feature(in[1], "input features");
  expect_xyz(in[2], "input centres");
  expect_dtype(in[3], DType::kI32, "input idx");
  const int64_t n = in[0].shape[1], npoint = in[2].shape[1];
  if (in[1].shape.rank() != 2 || in[1].shape[1] != n)
    throw std::invalid_argument("input features must be [C, " + std::to_string(n) +
                                "] like xyz, got " + in[1].shape.str());
  const Shape& is = in[3].shape;
  if (is.rank() != 2 || is[0] != npoint || is[1] < offset_ + nsample_)
    throw std::invalid_argument("input idx must be [" + std::to_string(npoint) +
                                ", >= " + std::to_string(offset_ + nsample_) + "] (columns " +
                                std::to_string(offset_) + ".." +
                                std::to_string(offset_ + nsample_ - 1) + "), got " + is.str());
  const int64_t channels = in[1].shape[0];
  checked_u32((3 + channels) * npoint * nsample_, "output size");
  checked_u32(channels * n, "C x N");
  // The relative coordinates are stored with the features, in their precision.
  return {TensorDesc{Shape{3 + channels, npoint, nsample_}, in[1].dtype}};
}

void GroupPointsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                           const std::vector<BoundTensor>& out) const {
  const DType features = in[1].desc.dtype;
  const VkFormat formats[3] = {VK_FORMAT_R32_SFLOAT, feature_texel_format(features, 1),
                               VK_FORMAT_R32_SFLOAT};
  for (int i : {0, 1, 2})
    if (!rec.texel_buffer_fits(formats[i], static_cast<uint64_t>(in[i].desc.shape.numel())))
      throw std::invalid_argument("input " + std::to_string(i) + " " + in[i].desc.str() +
                                  " is larger than this device's texel buffers");
  struct Push {
    uint32_t n, channels, npoint, nsample, total, offset;
    PVN3D_PUSH_FIELDS(Push, n, channels, npoint, nsample, total, offset)
  } push{static_cast<uint32_t>(in[0].desc.shape[1]), static_cast<uint32_t>(in[1].desc.shape[0]),
         static_cast<uint32_t>(in[2].desc.shape[1]), static_cast<uint32_t>(nsample_),
         static_cast<uint32_t>(in[3].desc.shape[1]), static_cast<uint32_t>(offset_)};
  expect_within_loop_budget(rec, push.channels + 5,
                            "group_points of " + std::to_string(push.channels) + " channels");
  const Pipeline& pipe = rec.pipeline(feature_shader(rec, features, shaders::group_points,
                                                     shaders::group_points_fp16, "group_points"),
                                      SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::texel_read(in[1], formats[1]),
                              Binding::texel_read(in[2], VK_FORMAT_R32_SFLOAT),
                              Binding::read(in[3]), Binding::write(out[0])};
  rec.dispatch(
      pipe, bindings, push,
      grid_1d(static_cast<uint64_t>(push.npoint) * push.nsample, kLocal, rec.device().limits));
}

TensorId add_group_points(Graph& g, const std::string& name, TensorId xyz, TensorId features,
                          TensorId centres, TensorId idx, int64_t offset, int64_t nsample) {
  return g.add1(name, std::make_shared<GroupPointsOp>(offset, nsample),
                {xyz, features, centres, idx});
}

std::vector<float> group_points_reference(std::span<const float> xyz,
                                          std::span<const float> features, int64_t channels,
                                          int64_t n, std::span<const float> centres, int64_t npoint,
                                          std::span<const int32_t> idx, int64_t total,
                                          int64_t offset, int64_t nsample) {
  std::vector<float> out(static_cast<size_t>((3 + channels) * npoint * nsample));
  for (int64_t j = 0; j < npoint; ++j) {
    for (int64_t s = 0; s < nsample; ++s) {
      const int64_t k = idx[j * total + offset + s];
      for (int64_t c = 0; c < 3 + channels; ++c) {
        const float v =
            c < 3 ? xyz[c * n + k] - centres[c * npoint + j] : features[(c - 3) * n + k];
        out[(c * npoint + j) * nsample + s] = v;
      }
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
