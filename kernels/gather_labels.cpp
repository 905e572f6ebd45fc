#include "kernels/gather_labels.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "kernels/frame_resample.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;

// The geometry words this op reads (shaders/include/frame_geometry.glsl).
constexpr size_t kWidth = 0, kHeight = 1, kStride = 2, kA = 7, kB = 8, kBx = 9, kBy = 10,
                 kDepthF32 = 11;

}  // namespace

std::vector<TensorDesc> GatherLabelsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "label frame, geometry, choose");
  expect_dtype(in[0], DType::kI32, "label frame");
  expect_rank(in[0], 1, "label frame [words]");
  expect_desc(in[1], i32({kFrameWords}), "label geometry");
  expect_dtype(in[2], DType::kI32, "choose");
  expect_rank(in[2], 1, "choose [N]");
  if (h_ < 1 || h_ > kMaxModelSide || w_ < 1 || w_ > kMaxModelSide)
    throw std::invalid_argument("gather_labels: the model's size " + std::to_string(w_) + " x " +
                                std::to_string(h_) + " must be 1 to " +
                                std::to_string(kMaxModelSide) + " a side");
  if (classes_ < 1 || classes_ > 65536)
    throw std::invalid_argument("gather_labels: classes = " + std::to_string(classes_) +
                                " must be 1 to 65536");
  checked_i32(in[2].shape[0], "points");
  return {i32(Shape{in[2].shape[0]})};
}

void GatherLabelsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                            const std::vector<BoundTensor>& out) const {
  struct Push {
    int32_t h, w, n, classes;
    PVN3D_PUSH_FIELDS(Push, h, w, n, classes)
  } push{static_cast<int32_t>(h_), static_cast<int32_t>(w_),
         static_cast<int32_t>(in[2].desc.shape[0]), static_cast<int32_t>(classes_)};
  const Pipeline& pipe = rec.pipeline(shaders::gather_labels, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(static_cast<uint64_t>(push.n), kLocal, rec.device().limits));
}

TensorId add_gather_labels(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                           TensorId choose, int64_t height, int64_t width, int64_t classes) {
  return g.add1(name, std::make_shared<GatherLabelsOp>(height, width, classes),
                {frame, geometry, choose});
}

std::vector<int32_t> gather_labels_reference(std::span<const uint8_t> frame,
                                             std::span<const int32_t> geo,
                                             std::span<const int32_t> choose, int64_t height,
                                             int64_t width, int64_t classes) {
  if (geo[kDepthF32] != 0)
    throw std::invalid_argument("gather_labels_reference: the geometry is not of u16 values");
  const int64_t a = geo[kA], b = geo[kB];
  auto nearest = [&](int64_t base, int64_t u, int64_t size) {
    return std::min((base + a * (2 * u + 1)) / (2 * b), size - 1);
  };
  std::vector<int32_t> out(choose.size(), 0);
  for (size_t i = 0; i < choose.size(); ++i) {
    const int64_t k = choose[i];
    if (k < 0 || k >= height * width) continue;
    const int64_t x = nearest(geo[kBx], k % width, geo[kWidth]);
    const int64_t y = nearest(geo[kBy], k / width, geo[kHeight]);
    uint16_t value = 0;
    std::memcpy(&value, frame.data() + static_cast<size_t>(y * geo[kStride] + x * 2), 2);
    out[i] = value < classes ? value : 0;
  }
  return out;
}

}  // namespace pvn3d::kernels
