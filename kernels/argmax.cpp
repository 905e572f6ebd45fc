#include "kernels/argmax.h"

#include <array>
#include <memory>

#include "kernels/loop_budget.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 128;
}

std::vector<TensorDesc> ArgmaxOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "logits");
  expect_dtype(in[0], DType::kF32, "logits");
  expect_rank(in[0], 2, "logits [C, N]");
  expect_count_fits(in[0].shape.numel(), "logits");
  return {i32({in[0].shape[1]})};
}

void ArgmaxOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                      const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, classes;
    PVN3D_PUSH_FIELDS(Push, n, classes)
  } push{static_cast<uint32_t>(in[0].desc.shape[1]), static_cast<uint32_t>(in[0].desc.shape[0])};
  expect_within_loop_budget(rec, push.classes + 1, "argmax over " + in[0].desc.str());
  const Pipeline& pipe = rec.pipeline(shaders::argmax, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.n, kLocal, rec.device().limits));
}

TensorId add_argmax(Graph& g, const std::string& name, TensorId logits) {
  return g.add1(name, std::make_shared<ArgmaxOp>(), {logits});
}

std::vector<int32_t> argmax_reference(std::span<const float> logits, int64_t classes, int64_t n) {
  std::vector<int32_t> labels(n, 0);
  for (int64_t i = 0; i < n; ++i) {
    float best = logits[i];
    for (int64_t c = 1; c < classes; ++c) {
      if (logits[c * n + i] > best) {
        best = logits[c * n + i];
        labels[i] = static_cast<int32_t>(c);
      }
    }
  }
  return labels;
}

}  // namespace pvn3d::kernels
