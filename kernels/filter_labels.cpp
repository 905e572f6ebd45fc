#include "kernels/filter_labels.h"

#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 128;
}

std::vector<TensorDesc> FilterLabelsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "labels, slot_of, inliers");
  expect_dtype(in[0], DType::kI32, "labels");
  expect_rank(in[0], 1, "labels [N]");
  const int64_t n = in[0].shape[0];
  expect_desc(in[1], i32({n}), "slot_of");
  if (in[2].dtype != DType::kI32 || in[2].shape.numel() != n)
    throw std::invalid_argument("inliers must be i32 with " + std::to_string(n) +
                                " elements, got " + in[2].str());
  return {i32({n})};
}

void FilterLabelsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                            const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n;
    PVN3D_PUSH_FIELDS(Push, n)
  } push{static_cast<uint32_t>(in[0].desc.shape[0])};
  const Pipeline& pipe = rec.pipeline(shaders::filter_labels, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.n, kLocal, rec.device().limits));
}

TensorId add_filter_labels(Graph& g, const std::string& name, TensorId labels, TensorId slot_of,
                           TensorId inliers) {
  return g.add1(name, std::make_shared<FilterLabelsOp>(), {labels, slot_of, inliers});
}

std::vector<int32_t> filter_labels_reference(std::span<const int32_t> labels,
                                             std::span<const int32_t> slot_of,
                                             std::span<const int32_t> inliers) {
  std::vector<int32_t> out(labels.size(), -1);
  for (size_t i = 0; i < labels.size(); ++i) {
    const int32_t s = slot_of[i];
    if (labels[i] >= 0 && s >= 0 && inliers[s] != 0) out[i] = labels[i];
  }
  return out;
}

}  // namespace pvn3d::kernels
