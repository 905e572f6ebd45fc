#include "kernels/cluster_instances.h"

#include <array>
#include <cmath>
#include <memory>

#include "kernels/mean_shift.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 64;
int rounds_of(const ClusterInstancesOptions& o) {
  return o.rounds > 0 ? o.rounds : 4 * o.per_class;
}
}  // namespace

ClusterInstancesOp::ClusterInstancesOp(ClusterInstancesOptions options) : options_(options) {
  if (options.per_class < 1 || options.per_class > 64)
    throw std::invalid_argument("cluster_instances: per_class must be in 1..64");
  if (options.min_votes < 1)
    throw std::invalid_argument("cluster_instances: min_votes must be >= 1");
  if (!(options.bandwidth > 0) || !std::isfinite(options.bandwidth))
    throw std::invalid_argument("cluster_instances: the bandwidth must be positive and finite");
  if (options.rounds < 0 || options.rounds > 4096)
    throw std::invalid_argument("cluster_instances: rounds must be in 0..4096");
}

std::vector<TensorDesc> ClusterInstancesOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "seeds, density, offsets");
  const TensorDesc& s = in[0];
  expect_dtype(s, DType::kF32, "seeds");
  if (s.shape.rank() != 3 || s.shape[0] != 1 || s.shape[2] != 4)
    throw std::invalid_argument("seeds must be [1, N, 4], got " + s.str());
  const int64_t n = s.shape[1];
  if (n > 65535) throw std::invalid_argument("more than 65535 seeds");
  expect_desc(in[1], i32({1, n}), "density");
  expect_dtype(in[2], DType::kI32, "offsets");
  expect_rank(in[2], 1, "offsets [classes + 1]");
  const int64_t classes = in[2].shape[0] - 1;
  if (classes < 1) throw std::invalid_argument("offsets must have at least 2 entries");
  // Loop runs per SIMD group (docs/developing.md, "The loop budget"): the clearing loops
  // (N / 64 + 1, 8 per_class + 1), then per round its own run and two strided loops over the
  // class's seeds (N / 64 + 1 each); lavapipe ends a group's loops after 65535.
  const int64_t per_invocation = (n + 63) / 64;
  if (rounds_of(options_) * (2 * per_invocation + 3) + per_invocation + 8 * options_.per_class + 8 >
      60000)
    throw std::invalid_argument(std::to_string(rounds_of(options_)) + " rounds over " +
                                std::to_string(n) + " seeds are more than one workgroup may loop");
  return {f32({classes * options_.per_class, kInstanceTableWidth}), i32({n})};
}

void ClusterInstancesOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, classes, per_class, min_votes, rounds;
    float bandwidth;
    PVN3D_PUSH_FIELDS(Push, n, classes, per_class, min_votes, rounds, bandwidth)
  } push{static_cast<uint32_t>(in[0].desc.shape[1]), static_cast<uint32_t>(in[2].desc.shape[0] - 1),
         static_cast<uint32_t>(options_.per_class),  static_cast<uint32_t>(options_.min_votes),
         static_cast<uint32_t>(rounds_of(options_)), options_.bandwidth};
  const Pipeline& pipe = rec.pipeline(shaders::cluster_instances, SpecConstants().set(0, kLocal));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::read_write(out[1]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, {push.classes, 1, 1});
}

TensorId add_cluster_instances(Graph& g, const std::string& name, TensorId seeds, TensorId density,
                               TensorId offsets, const ClusterInstancesOptions& options) {
  return g.add(name, std::make_shared<ClusterInstancesOp>(options), {seeds, density, offsets})[0];
}

std::vector<float> cluster_instances_reference(std::span<const float> seeds,
                                               std::span<const int32_t> density,
                                               std::span<const int32_t> offsets,
                                               const ClusterInstancesOptions& options) {
  const int64_t classes = static_cast<int64_t>(offsets.size()) - 1;
  const int per_class = options.per_class;
  const float bw2 = options.bandwidth * options.bandwidth;
  std::vector<float> table(classes * per_class * kInstanceTableWidth, 0.0f);
  std::vector<int> taken(density.size(), 0);
  for (int64_t g = 0; g < classes; ++g) {
    const int64_t begin = offsets[g], end = offsets[g + 1];
    int accepted = 0;
    for (int round = 0; round < rounds_of(options) && accepted < per_class; ++round) {
      int64_t star = -1;
      for (int64_t s = begin; s < end; ++s)
        if (!taken[s] && (star < 0 || density[s] > density[star])) star = s;
      if (star < 0) break;
      const float* c = &seeds[star * 4];
      int merged = 0;
      for (int64_t s = begin; s < end; ++s) {
        if (!taken[s] && distance2_f32(&seeds[s * 4], c) < bw2) {
          taken[s] = round + 1;
          ++merged;
        }
      }
      if (merged < options.min_votes) continue;
      float* row = &table[(g * per_class + accepted) * kInstanceTableWidth];
      row[0] = c[0];
      row[1] = c[1];
      row[2] = c[2];
      row[3] = static_cast<float>(merged);
      row[4] = static_cast<float>(g);
      row[5] = static_cast<float>(density[star]);
      row[6] = static_cast<float>(star);
      ++accepted;
    }
  }
  return table;
}

}  // namespace pvn3d::kernels
