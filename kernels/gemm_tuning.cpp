#include "kernels/gemm_tuning.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "kernels/variant_timing.h"
#include "runtime/plan.h"

namespace pvn3d::kernels {

int64_t tuning_columns(int64_t n) {
  constexpr int64_t kMaxColumns = 4096;
  return n <= kMaxColumns ? n : kMaxColumns + n % 4;
}

double time_gemm_variant(Context& ctx, int64_t m, int64_t k, int64_t n, GemmVariant variant,
                         DType features, int reps) {
  if (variant == GemmVariant::kAuto)
    throw std::invalid_argument("time_gemm_variant: name a variant, not auto");
  // Values do not change the time (no denormals, no data-dependent control flow).
  const std::vector<float> w(static_cast<size_t>(m * k), 0.01f);
  const std::vector<float> bias(static_cast<size_t>(m), 0.5f);
  Graph g;
  const TensorId x = g.input("x", TensorDesc{Shape{k, n}, features});
  const GemmOptions options{
      .relu = true, .variant = variant, .allow_fp16_operands = variant == GemmVariant::kCoopMat};
  g.output("y", add_gemm(g, "gemm", x, w, bias, m, k, options));
  PlanOptions plan_options;
  plan_options.profile = true;
  Plan plan(ctx, std::move(g), plan_options);
  plan.set_input("x", std::vector<float>(static_cast<size_t>(k * n), 0.25f));
  return fastest_profiled_run_ms(plan, reps);
}

}  // namespace pvn3d::kernels
