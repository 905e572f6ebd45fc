// How the direct convolution's shaders (conv2d: texel-buffer register blocks, conv2d_tiled:
// shared-memory tiles) are timed for the variant tuner (runtime/variant_tuner.h): one Conv2dOp of
// the layer's parameters in a plan of its own, on the same context, with GPU timestamps.
#pragma once

#include <cstdint>

#include "kernels/conv2d.h"
#include "runtime/context.h"

namespace pvn3d::kernels {

// The input rows a convolution over an h-row input is timed at: enough for at most 4096 output
// pixels (and at least one output row). Both shaders' cost per output pixel does not depend on
// how many rows there are, so timing a band keeps a full network's tuning short.
int64_t conv2d_tuning_rows(const Conv2dParams& p, int64_t h, int64_t w);

// The fastest of `reps` runs after one warm-up, milliseconds, of `p` over a [Cin, h, w] input of
// `features` forced to `variant` (never kAuto, so the timing plan does not tune again).
double time_conv2d_variant(Context& ctx, const Conv2dParams& p, int64_t h, int64_t w,
                           Conv2dVariant variant, DType features = DType::kF32, int reps = 2);

}  // namespace pvn3d::kernels
