// How the GEMM's variants are timed for the variant tuner (runtime/variant_tuner.h): one GEMM
// node of the shape in a plan of its own, on the same context, with GPU timestamps.
#pragma once

#include <cstdint>

#include "kernels/gemm.h"
#include "runtime/context.h"

namespace pvn3d::kernels {

// The columns a GEMM of N columns is timed at: all of them up to 4096, else 4096 plus N's
// remainder mod 4 (which decides the shader's vector loads). The choice between register blocks
// depends on M, K and that, not on how many column blocks there are; timing fewer keeps the
// full network's tuning to seconds.
int64_t tuning_columns(int64_t n);

// The fastest of `reps` runs after one warm-up, milliseconds, of an M x K x N GEMM forced to
// `variant` (never kAuto, so the timing plan does not tune again), with `features` storage.
double time_gemm_variant(Context& ctx, int64_t m, int64_t k, int64_t n, GemmVariant variant,
                         DType features = DType::kF32, int reps = 2);

}  // namespace pvn3d::kernels
