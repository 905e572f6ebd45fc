#include "kernels/conv2d_winograd.h"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/error.h"
#include "runtime/int_math.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocalX = 64;

int components(int tile) {
  return (tile + 2) * (tile + 2);
}

void check_tile(int tile) {
  if (tile != 2 && tile != 4)
    throw std::invalid_argument("Winograd tile must be 2 or 4, got " + std::to_string(tile));
}

int activation_code(Activation a) {
  return a == Activation::kNone ? 0 : a == Activation::kRelu ? 1 : 2;
}

// G of F(2,3) and F(4,3) (rows: the A transformed taps, columns: the 3 kernel taps).
const double kG2[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
const double kG4[6][3] = {{1.0 / 4, 0, 0},
                          {-1.0 / 6, -1.0 / 6, -1.0 / 6},
                          {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                          {1.0 / 24, 1.0 / 12, 1.0 / 6},
                          {1.0 / 24, -1.0 / 12, 1.0 / 6},
                          {0, 0, 1}};

double g_at(int tile, int i, int k) {
  return tile == 2 ? kG2[i][k] : kG4[i][k];
}

}  // namespace

int64_t WinogradTiling::tiles_in_band(int64_t row0) const {
  return std::min(band_rows, tiles_y - row0) * tiles_x;
}

int64_t WinogradTiling::padded_tiles(int64_t row0) const {
  return align_up(tiles_in_band(row0), 8);
}

WinogradTiling plan_winograd(int tile, int64_t cin, int64_t cout, int64_t out_h, int64_t out_w,
                             size_t band_bytes) {
  check_tile(tile);
  WinogradTiling t;
  t.tile = tile;
  t.tiles_y = (out_h + tile - 1) / tile;
  t.tiles_x = (out_w + tile - 1) / tile;
  const int64_t row_bytes = int64_t{components(tile)} * std::max(cin, cout) * t.tiles_x * 4;
  const int64_t fit = std::max<int64_t>(1, static_cast<int64_t>(band_bytes) / row_bytes);
  t.bands = (t.tiles_y + fit - 1) / fit;
  // Even bands: the same work each, and the last one not a sliver.
  t.band_rows = (t.tiles_y + t.bands - 1) / t.bands;
  t.bands = (t.tiles_y + t.band_rows - 1) / t.band_rows;
  return t;
}

int64_t winograd_component_stride(int64_t channels, int64_t padded_tiles) {
  return align_up(channels * padded_tiles, 64);
}

WinogradInputOp::WinogradInputOp(int tile, int64_t pad_h, int64_t pad_w,
                                 const WinogradTiling& tiling, int64_t row0)
    : tile_(tile), pad_h_(pad_h), pad_w_(pad_w), tiling_(tiling), row0_(row0) {
  check_tile(tile);
}

std::vector<TensorDesc> WinogradInputOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  const TensorDesc& x = in[0];
  if (!is_float(x.dtype) || x.shape.rank() != 3)
    throw std::invalid_argument("input x must be f32 or f16 [C, H, W], got " + x.str());
  const int64_t stride = winograd_component_stride(x.shape[0], tiling_.padded_tiles(row0_));
  checked_i32(x.shape.numel(), "input elements");
  checked_i32(components(tile_) * stride, "transformed elements");
  return {f32(Shape{components(tile_), stride})};
}

void WinogradInputOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  const Shape& xs = in[0].desc.shape;
  const int64_t tpad = tiling_.padded_tiles(row0_);
  struct Push {
    int32_t cin, h, w, pad_h, pad_w, tiles_x, row0, t, tpad, estride;
    PVN3D_PUSH_FIELDS(Push, cin, h, w, pad_h, pad_w, tiles_x, row0, t, tpad, estride)
  } push{checked_i32(xs[0], "Cin"),         checked_i32(xs[1], "H"),
         checked_i32(xs[2], "W"),           checked_i32(pad_h_, "pad_h"),
         checked_i32(pad_w_, "pad_w"),      checked_i32(tiling_.tiles_x, "tiles_x"),
         checked_i32(row0_, "row0"),        checked_i32(tiling_.tiles_in_band(row0_), "tiles"),
         checked_i32(tpad, "padded tiles"), checked_i32(out[0].desc.shape[1], "component stride")};
  // f16 features are read through an r16f texel buffer (widened by texelFetch); the transformed
  // tiles stay f32 either way (see add_conv2d_winograd).
  const VkFormat x_format = feature_texel_format(in[0].desc.dtype, 1);
  if (!rec.texel_buffer_fits(x_format, static_cast<uint64_t>(xs.numel())))
    throw GraphError("the Winograd input " + xs.str() + " is too large for a texel buffer here");
  const Pipeline& pipe = rec.pipeline(shaders::conv2d_winograd_input,
                                      SpecConstants().set(0, kLocalX).set_int(1, tile_));
  const Binding bindings[] = {Binding::texel_read(in[0], x_format), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push,
               {group_count(tpad / 4, kLocalX), static_cast<uint32_t>(xs[0]), 1});
}

WinogradOutputOp::WinogradOutputOp(int tile, int64_t cout, int64_t out_h, int64_t out_w,
                                   Activation act, bool residual, const WinogradTiling& tiling,
                                   int64_t row0)
    : tile_(tile),
      cout_(cout),
      out_h_(out_h),
      out_w_(out_w),
      act_(act),
      residual_(residual),
      tiling_(tiling),
      row0_(row0) {
  check_tile(tile);
}

std::vector<TensorDesc> WinogradOutputOp::infer(const std::vector<TensorDesc>& in) const {
  const bool prelu = act_ == Activation::kPrelu;
  const std::string names =
      std::string("products, bias") + (residual_ ? ", residual" : "") + (prelu ? ", slope" : "");
  expect_input_count(in, 2 + (residual_ ? 1 : 0) + (prelu ? 1 : 0), names.c_str());
  const int64_t stride = winograd_component_stride(cout_, tiling_.padded_tiles(row0_));
  if (in[0] != f32(Shape{components(tile_), stride}))
    throw std::invalid_argument("products must be " + f32(Shape{components(tile_), stride}).str() +
                                ", got " + in[0].str());
  // The bias decides the output's precision; residual and slope must match it.
  expect_feature(in[1], "packed bias");
  const DType features = in[1].dtype;
  expect_desc(in[1], TensorDesc{Shape{gemm_padded_rows(cout_)}, features}, "packed bias");
  const TensorDesc out{Shape{cout_, out_h_, out_w_}, features};
  size_t next = 2;
  if (residual_) expect_desc(in[next++], out, "residual");
  if (act_ == Activation::kPrelu)
    expect_desc(in[next], TensorDesc{Shape{1}, features}, "PReLU slope");
  checked_i32(out.shape.numel(), "output elements");
  return {out};
}

void WinogradOutputOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                              const std::vector<BoundTensor>& out) const {
  // Absent residual and slope bindings are filled with the bias (declared, never read).
  size_t next = 2;
  const BoundTensor& residual = residual_ ? in[next++] : in[1];
  const BoundTensor& slope = act_ == Activation::kPrelu ? in[next] : in[1];
  const int64_t tiles = tiling_.tiles_in_band(row0_);
  struct Push {
    int32_t cout, ho, wo, tiles_x, row0, t, tpad, mstride;
    PVN3D_PUSH_FIELDS(Push, cout, ho, wo, tiles_x, row0, t, tpad, mstride)
  } push{checked_i32(cout_, "Cout"),
         checked_i32(out_h_, "Ho"),
         checked_i32(out_w_, "Wo"),
         checked_i32(tiling_.tiles_x, "tiles_x"),
         checked_i32(row0_, "row0"),
         checked_i32(tiles, "tiles"),
         checked_i32(tiling_.padded_tiles(row0_), "padded tiles"),
         checked_i32(in[0].desc.shape[1], "component stride")};
  SpecConstants spec;
  spec.set(0, kLocalX).set_int(1, tile_).set_int(2, activation_code(act_)).set_bool(3, residual_);
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, out[0].desc.dtype, shaders::conv2d_winograd_output,
                                  shaders::conv2d_winograd_output_fp16, "conv2d (Winograd)"),
                   spec);
  if (!rec.texel_buffer_fits(VK_FORMAT_R32_SFLOAT, static_cast<uint64_t>(in[0].desc.shape.numel())))
    throw GraphError("the Winograd products are too large for a texel buffer here");
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::read(in[1]), Binding::read(residual), Binding::read(slope),
                              Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push,
               {group_count(tiles, kLocalX), static_cast<uint32_t>(cout_), 1});
}

std::vector<float> winograd_weights(std::span<const float> weight, int64_t cout, int64_t cin,
                                    int tile) {
  check_tile(tile);
  const int a = tile + 2;
  const int64_t per = cout * cin;
  std::vector<float> u(static_cast<size_t>(a * a * per));
  for (int64_t o = 0; o < cout; ++o) {
    for (int64_t c = 0; c < cin; ++c) {
      const float* g = weight.data() + (o * cin + c) * 9;
      double gg[6][3];  // G g
      for (int i = 0; i < a; ++i)
        for (int k = 0; k < 3; ++k)
          gg[i][k] =
              g_at(tile, i, 0) * g[k] + g_at(tile, i, 1) * g[3 + k] + g_at(tile, i, 2) * g[6 + k];
      for (int i = 0; i < a; ++i)
        for (int j = 0; j < a; ++j) {
          const double v = gg[i][0] * g_at(tile, j, 0) + gg[i][1] * g_at(tile, j, 1) +
                           gg[i][2] * g_at(tile, j, 2);
          u[(i * a + j) * per + o * cin + c] = static_cast<float>(v);
        }
    }
  }
  return u;
}

TensorId add_conv2d_winograd(Graph& g, const std::string& name, TensorId x, const Conv2dParams& p,
                             const Conv2dWeights& w, TensorId residual, TensorId into,
                             const WinogradOptions& options) {
  const std::string where = "conv2d '" + name + "' (Winograd): ";
  if (p.kernel_h != 3 || p.kernel_w != 3 || p.stride_h != 1 || p.stride_w != 1 ||
      p.dilation_h != 1 || p.dilation_w != 1)
    throw GraphError(where + "needs a 3x3 stride-1 dilation-1 kernel, got " + p.str());
  if (options.tile != 2 && options.tile != 4)
    throw GraphError(where + "tile must be 2 or 4, got " + std::to_string(options.tile));
  const TensorDesc& xd = g.desc(x);
  if (xd.shape.rank() != 3 || xd.shape[0] != p.in_channels)
    throw GraphError(where + "input must be [" + std::to_string(p.in_channels) + ", H, W], got " +
                     xd.shape.str());
  const int64_t ho = p.out_h(xd.shape[1]), wo = p.out_w(xd.shape[2]);
  if (ho <= 0 || wo <= 0)
    throw GraphError(where + "input " + xd.shape.str() + " is smaller than the kernel");
  // A copy: xd refers into the graph, which the tensors added below may move.
  const DType features = xd.dtype;
  const TensorDesc out_desc{Shape{p.out_channels, ho, wo}, features};
  TensorId y = into.valid() ? into : g.tensor(name, out_desc);

  const int a = options.tile + 2;
  const int e_count = a * a;
  const int64_t cin = p.in_channels, cout = p.out_channels, coutpad = gemm_padded_rows(cout);
  const WinogradTiling tiling = plan_winograd(options.tile, cin, cout, ho, wo, options.band_bytes);

  // Constants shared by every band: the transformed weights, a zero GEMM bias (the bias is added
  // after the output transform), the real bias, the slope. With f16 features the transformed
  // tiles V, the products M and so the transformed weights stay f32: F(4x4, 3x3)'s output
  // transform sums 36 products with coefficients up to 8 that largely cancel, so a half rounding
  // of M would come out amplified; bias, slope and output follow the features.
  const std::vector<float> u = winograd_weights(w.weight, cout, cin, options.tile);
  std::vector<TensorId> ut(e_count);
  for (int e = 0; e < e_count; ++e)
    ut[e] =
        g.constant(name + ".weight.e" + std::to_string(e), Shape{cin, coutpad},
                   pack_gemm_weights(std::span(u).subspan(e * cout * cin, cout * cin), cout, cin));
  const std::vector<float> zeros(static_cast<size_t>(coutpad), 0.0f);
  TensorId zero_bias = g.constant(name + ".gemm_bias", Shape{coutpad}, zeros);
  TensorId bias =
      g.constant(name + ".bias", Shape{coutpad}, pack_conv2d_bias(w.bias, cout), features);
  TensorId slope;
  if (p.activation == Activation::kPrelu)
    slope = g.constant(name + ".slope", Shape{1}, w.slope, features);

  const auto gemm = std::make_shared<GemmOp>(cout, cin, GemmOptions{.variant = options.gemm});
  const auto output = [&](int64_t row0) {
    return std::make_shared<WinogradOutputOp>(options.tile, cout, ho, wo, p.activation, p.residual,
                                              tiling, row0);
  };
  for (int64_t b = 0; b < tiling.bands; ++b) {
    const int64_t row0 = b * tiling.band_rows;
    const int64_t tpad = tiling.padded_tiles(row0);
    const std::string band = ".b" + std::to_string(b);
    const int64_t vstride = winograd_component_stride(cin, tpad);
    const int64_t mstride = winograd_component_stride(cout, tpad);
    TensorId v = g.tensor(name + "/V" + band, f32(Shape{e_count, vstride}));
    TensorId m = g.tensor(name + "/M" + band, f32(Shape{e_count, mstride}));
    g.add(name + "/in" + band,
          std::make_shared<WinogradInputOp>(options.tile, p.pad_h, p.pad_w, tiling, row0), {x},
          {v});
    for (int e = 0; e < e_count; ++e) {
      const std::string comp = band + ".e" + std::to_string(e);
      TensorId ve = g.view(name + "/V" + comp, v, e * vstride, f32(Shape{cin, tpad}));
      TensorId me = g.view(name + "/M" + comp, m, e * mstride, f32(Shape{cout, tpad}));
      g.add(name + "/gemm" + comp, gemm, {ve, ut[e], zero_bias}, {me});
    }
    std::vector<TensorId> inputs = {m, bias};
    if (p.residual) inputs.push_back(residual);
    if (slope.valid()) inputs.push_back(slope);
    g.add(name + "/out" + band, output(row0), inputs, {y});
  }
  return y;
}

}  // namespace pvn3d::kernels
