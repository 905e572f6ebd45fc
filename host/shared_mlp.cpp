#include "host/shared_mlp.h"

#include <algorithm>
#include <memory>

#include "kernels/gemm.h"
#include "runtime/error.h"

namespace pvn3d {

TensorId add_conv1x1(Graph& g, const std::string& name, TensorId x, std::span<const float> w,
                     std::span<const float> b, int64_t out, int64_t in, bool relu, TensorId into) {
  if (!into.valid()) return kernels::add_gemm(g, name, x, w, b, out, in, {.relu = relu});
  if (b.size() != static_cast<size_t>(out))
    throw GraphError("conv '" + name + "': the bias has " + std::to_string(b.size()) +
                     " values, expected " + std::to_string(out));
  std::vector<float> bias(static_cast<size_t>(kernels::gemm_padded_rows(out)), 0.0f);
  std::copy(b.begin(), b.end(), bias.begin());
  const DType features = g.desc(x).dtype;  // weights are stored like the features
  TensorId bt =
      g.constant(name + ".bias", Shape{static_cast<int64_t>(bias.size())}, bias, features);
  TensorId wt = g.constant(name + ".weight", Shape{in, kernels::gemm_padded_rows(out)},
                           kernels::pack_gemm_weights(w, out, in), features);
  return g.add1(name,
                std::make_shared<kernels::GemmOp>(out, in, kernels::GemmOptions{.relu = relu}),
                {x, wt, bt}, {into});
}

TensorId add_conv1x1_device_bias(Graph& g, const std::string& name, TensorId x,
                                 std::span<const float> w, int64_t out, int64_t in, TensorId bias,
                                 bool relu) {
  if (w.size() != static_cast<size_t>(out * in))
    throw GraphError("conv '" + name + "': the weight has " + std::to_string(w.size()) +
                     " values, expected " + std::to_string(out) + " x " + std::to_string(in));
  TensorId wt = g.constant(name + ".weight", Shape{in, kernels::gemm_padded_rows(out)},
                           kernels::pack_gemm_weights(w, out, in), g.desc(x).dtype);
  return g.add1(name,
                std::make_shared<kernels::GemmOp>(out, in, kernels::GemmOptions{.relu = relu}),
                {x, wt, bias});
}

TensorId add_shared_mlp(Graph& g, const WeightStore& weights, const std::string& prefix, TensorId x,
                        int64_t in, const std::vector<int>& widths, TensorId into) {
  for (size_t l = 0; l < widths.size(); ++l) {
    const std::string layer = prefix + ".layer" + std::to_string(l);
    const int64_t out = widths[l];
    const FoldedConv f =
        fold_conv(weights, layer + ".conv", {out, in, 1, 1}, false, layer + ".normlayer.bn");
    x = add_conv1x1(g, layer, x, f.weight, f.bias, out, in, true,
                    l + 1 == widths.size() ? into : TensorId{});
    in = out;
  }
  return x;
}

}  // namespace pvn3d
