#include "kernels/elementwise.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;  // within every device's guaranteed 128 invocations
constexpr size_t kMaxRank = 4;

// Strides of `s` (right-aligned to rank 4) as seen from an output of shape `out`; 0 on
// broadcast dimensions.
std::array<uint32_t, 4> broadcast_strides(const Shape& s, const Shape& out) {
  std::array<uint32_t, 4> strides{0, 0, 0, 0};
  const size_t pad = kMaxRank - s.rank();
  uint64_t stride = 1;
  for (int d = static_cast<int>(s.rank()) - 1; d >= 0; --d) {
    const int64_t dim = s[d];
    const int64_t out_dim = out[out.rank() - s.rank() + d];
    strides[pad + d] = dim == 1 && out_dim != 1 ? 0 : static_cast<uint32_t>(stride);
    stride *= static_cast<uint64_t>(dim);
  }
  return strides;
}

}  // namespace

Shape broadcast_shapes(const Shape& a, const Shape& b) {
  const size_t rank = std::max(a.rank(), b.rank());
  std::vector<int64_t> dims(rank);
  for (size_t i = 0; i < rank; ++i) {
    const int64_t da = i < rank - a.rank() ? 1 : a[i - (rank - a.rank())];
    const int64_t db = i < rank - b.rank() ? 1 : b[i - (rank - b.rank())];
    if (da != db && da != 1 && db != 1)
      throw std::invalid_argument("shapes " + a.str() + " and " + b.str() + " do not broadcast");
    dims[i] = std::max(da, db);
  }
  return Shape(std::move(dims));
}

std::string BinaryOp::type() const {
  std::string t = kind_ == BinaryKind::kAdd ? "add" : "mul";
  return relu_ ? t + "_relu" : t;
}

std::vector<TensorDesc> BinaryOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "a, b");
  expect_dtype(in[0], DType::kF32, "input a");
  expect_dtype(in[1], DType::kF32, "input b");
  Shape out = broadcast_shapes(in[0].shape, in[1].shape);
  if (out.rank() > kMaxRank)
    throw std::invalid_argument("rank " + std::to_string(out.rank()) + " is more than 4");
  expect_count_fits(out.numel(), "the output");
  return {f32(out)};
}

void BinaryOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                      const std::vector<BoundTensor>& out) const {
  const Shape& os = out[0].desc.shape;
  const bool broadcast = in[0].desc.shape != os || in[1].desc.shape != os;
  struct Push {
    uint32_t count;
    std::array<uint32_t, 4> dims;
    std::array<uint32_t, 4> a_stride;
    std::array<uint32_t, 4> b_stride;
    PVN3D_PUSH_FIELDS(Push, count, dims, a_stride, b_stride)
  } push{};
  push.count = static_cast<uint32_t>(os.numel());
  const size_t pad = kMaxRank - os.rank();
  for (size_t d = 0; d < kMaxRank; ++d)
    push.dims[d] = d < pad ? 1 : static_cast<uint32_t>(os[d - pad]);
  auto sa = broadcast_strides(in[0].desc.shape, os);
  auto sb = broadcast_strides(in[1].desc.shape, os);
  for (size_t d = 0; d < kMaxRank; ++d) {
    push.a_stride[d] = sa[d];
    push.b_stride[d] = sb[d];
  }
  SpecConstants spec;
  spec.set(0, kLocal)
      .set(1, kind_ == BinaryKind::kAdd ? 0 : 1)
      .set_bool(2, broadcast)
      .set_bool(3, relu_);
  const Pipeline& pipe = rec.pipeline(shaders::binary, spec);
  const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.count, kLocal, rec.device().limits));
}

std::vector<TensorDesc> ReluOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  expect_dtype(in[0], DType::kF32, "input");
  expect_count_fits(in[0].shape.numel(), "the input");
  return {in[0]};
}

void ReluOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                    const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t count;
    PVN3D_PUSH_FIELDS(Push, count)
  } push{static_cast<uint32_t>(in[0].desc.shape.numel())};
  const Pipeline& pipe = rec.pipeline(shaders::relu, SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.count, kLocal, rec.device().limits));
}

std::vector<TensorDesc> PReluOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "x, slopes");
  expect_dtype(in[0], DType::kF32, "input x");
  expect_dtype(in[1], DType::kF32, "slopes");
  const Shape& x = in[0].shape;
  const Shape& w = in[1].shape;
  if (w.rank() != 1 || (w[0] != 1 && (x.rank() == 0 || w[0] != x[0])))
    throw std::invalid_argument("slopes must be [1] or [C] with C = " +
                                (x.rank() ? std::to_string(x[0]) : std::string("?")) +
                                " channels of x " + x.str() + ", got " + w.str());
  expect_count_fits(x.numel(), "the input");
  return {in[0]};
}

void PReluOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                     const std::vector<BoundTensor>& out) const {
  const Shape& x = in[0].desc.shape;
  struct Push {
    uint32_t count, inner, channels;
    PVN3D_PUSH_FIELDS(Push, count, inner, channels)
  } push{static_cast<uint32_t>(x.numel()), static_cast<uint32_t>(x.numel_from(1)),
         static_cast<uint32_t>(in[1].desc.shape[0])};
  const Pipeline& pipe = rec.pipeline(shaders::prelu, SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.count, kLocal, rec.device().limits));
}

TensorId add_add(Graph& g, const std::string& name, TensorId a, TensorId b, bool relu) {
  return g.add1(name, std::make_shared<BinaryOp>(BinaryKind::kAdd, relu), {a, b});
}

TensorId add_mul(Graph& g, const std::string& name, TensorId a, TensorId b) {
  return g.add1(name, std::make_shared<BinaryOp>(BinaryKind::kMul, false), {a, b});
}

TensorId add_relu(Graph& g, const std::string& name, TensorId x) {
  return g.add1(name, std::make_shared<ReluOp>(), {x});
}

TensorId add_prelu(Graph& g, const std::string& name, TensorId x, std::span<const float> slopes) {
  TensorId w = g.constant(name + ".weight", Shape{static_cast<int64_t>(slopes.size())}, slopes);
  return g.add1(name, std::make_shared<PReluOp>(), {x, w});
}

std::vector<float> binary_reference(BinaryKind kind, bool relu, const Shape& a_shape,
                                    std::span<const float> a, const Shape& b_shape,
                                    std::span<const float> b) {
  const Shape out = broadcast_shapes(a_shape, b_shape);
  const auto sa = broadcast_strides(a_shape, out);
  const auto sb = broadcast_strides(b_shape, out);
  std::array<int64_t, 4> dims{1, 1, 1, 1};
  for (size_t d = 0; d < out.rank(); ++d)
    dims[kMaxRank - out.rank() + d] = out[d];
  std::vector<float> result(static_cast<size_t>(out.numel()));
  size_t i = 0;
  for (int64_t c0 = 0; c0 < dims[0]; ++c0)
    for (int64_t c1 = 0; c1 < dims[1]; ++c1)
      for (int64_t c2 = 0; c2 < dims[2]; ++c2)
        for (int64_t c3 = 0; c3 < dims[3]; ++c3, ++i) {
          const size_t ia = c0 * sa[0] + c1 * sa[1] + c2 * sa[2] + c3 * sa[3];
          const size_t ib = c0 * sb[0] + c1 * sb[1] + c2 * sb[2] + c3 * sb[3];
          float r = kind == BinaryKind::kAdd ? a[ia] + b[ib] : a[ia] * b[ib];
          result[i] = relu ? std::max(r, 0.0f) : r;
        }
  return result;
}

std::vector<float> relu_reference(std::span<const float> x) {
  std::vector<float> out(x.size());
  for (size_t i = 0; i < x.size(); ++i)
    out[i] = std::max(x[i], 0.0f);
  return out;
}

std::vector<float> prelu_reference(const Shape& x_shape, std::span<const float> x,
                                   std::span<const float> slopes) {
  const size_t inner = static_cast<size_t>(x_shape.numel_from(1));
  std::vector<float> out(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const float s = slopes.size() == 1 ? slopes[0] : slopes[(i / inner) % slopes.size()];
    out[i] = x[i] > 0 ? x[i] : s * x[i];
  }
  return out;
}

}  // namespace pvn3d::kernels
