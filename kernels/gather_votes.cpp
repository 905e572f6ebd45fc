#include "kernels/gather_votes.h"

#include <array>
#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 128;
}

std::vector<TensorDesc> GatherVotesOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, has_offsets_ ? 3 : 2, has_offsets_ ? "xyz, offsets, order" : "xyz, order");
  expect_dtype(in[0], DType::kF32, "xyz");
  expect_rank(in[0], 2, "xyz [3, N]");
  const int64_t n = in[0].shape[1];
  if (in[0].shape[0] != 3) throw std::invalid_argument("xyz must be [3, N], got " + in[0].str());
  int64_t batches = 1;
  if (has_offsets_) {
    const TensorDesc& o = in[1];
    expect_dtype(o, DType::kF32, "offsets");
    if (o.shape.rank() != 2 || o.shape[1] != n || o.shape[0] % 3 != 0)
      throw std::invalid_argument("offsets must be [3B, " + std::to_string(n) + "], got " +
                                  o.str());
    batches = o.shape[0] / 3;
  }
  expect_desc(in.back(), i32({n}), "order");
  expect_count_fits(batches * n * 4, "votes");
  return {f32({batches, n, 4})};
}

void GatherVotesOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                           const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, batches;
    PVN3D_PUSH_FIELDS(Push, n, batches)
  } push{static_cast<uint32_t>(out[0].desc.shape[1]), static_cast<uint32_t>(out[0].desc.shape[0])};
  const Pipeline& pipe =
      rec.pipeline(shaders::gather_votes, SpecConstants().set(0, kLocal).set_bool(1, has_offsets_));
  // Without offsets the shader never reads binding 1; xyz stands in for it.
  const BoundTensor& offsets = has_offsets_ ? in[1] : in[0];
  const Binding b[] = {Binding::read(in[0]), Binding::read(offsets), Binding::read(in.back()),
                       Binding::write(out[0])};
  rec.dispatch(pipe, b, push,
               grid_1d(uint64_t{push.n} * push.batches, kLocal, rec.device().limits));
}

TensorId add_gather_votes(Graph& g, const std::string& name, TensorId xyz,
                          std::optional<TensorId> offsets, TensorId order) {
  std::vector<TensorId> inputs = {xyz};
  if (offsets) inputs.push_back(*offsets);
  inputs.push_back(order);
  return g.add1(name, std::make_shared<GatherVotesOp>(offsets.has_value()), inputs);
}

std::vector<float> gather_votes_reference(std::span<const float> xyz,
                                          std::span<const float> offsets,
                                          std::span<const int32_t> order, int64_t batches) {
  const int64_t n = static_cast<int64_t>(order.size());
  std::vector<float> votes(batches * n * 4, 0.0f);
  for (int64_t b = 0; b < batches; ++b) {
    for (int64_t s = 0; s < n; ++s) {
      const int32_t i = order[s];
      if (i < 0) continue;
      float* v = &votes[(b * n + s) * 4];
      for (int c = 0; c < 3; ++c) {
        v[c] = xyz[c * n + i];
        if (!offsets.empty()) v[c] -= offsets[(b * 3 + c) * n + i];
      }
      v[3] = 1.0f;
    }
  }
  return votes;
}

}  // namespace pvn3d::kernels
