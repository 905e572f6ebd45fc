#include "kernels/convert_features.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/error.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

}  // namespace

ConvertFeaturesOp::ConvertFeaturesOp(DType to) : to_(to) {
  if (!is_float(to))
    throw std::invalid_argument(std::string("features convert to f32 or f16, not ") +
                                dtype_name(to));
}

std::string ConvertFeaturesOp::type() const {
  return to_ == DType::kF16 ? "to_f16" : "to_f32";
}

std::vector<TensorDesc> ConvertFeaturesOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  expect_dtype(in[0], to_ == DType::kF16 ? DType::kF32 : DType::kF16, "input x");
  checked_u32(in[0].shape.numel(), "elements");
  return {TensorDesc{in[0].shape, to_}};
}

void ConvertFeaturesOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                               const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t count;
    PVN3D_PUSH_FIELDS(Push, count)
  } push{static_cast<uint32_t>(in[0].desc.shape.numel())};
  require_fp16_storage(rec, type());  // both directions touch f16 storage
  const ShaderRef& shader =
      to_ == DType::kF16 ? shaders::features_to_f16 : shaders::features_to_f32;
  const Pipeline& pipe = rec.pipeline(shader, SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.count, kLocal, rec.device().limits));
}

TensorId add_convert_features(Graph& g, const std::string& name, TensorId x, DType to,
                              TensorId into) {
  if (g.desc(x).dtype == to) {
    if (!into.valid()) return x;
    throw GraphError("convert '" + name + "': the input is already " + dtype_name(to) +
                     "; copy it instead of converting");
  }
  std::vector<TensorId> dst;
  if (into.valid()) dst.push_back(into);
  return g.add1(name, std::make_shared<ConvertFeaturesOp>(to), {x}, dst);
}

}  // namespace pvn3d::kernels
