// Winograd F(m x m, 3 x 3) convolution (Lavin & Gray 2016), m = 2 or 4, for 3x3 stride-1
// dilation-1 convolutions with any zero padding. The image is cut into m x m output tiles; per
// tile the (m + 2)^2 transformed input values are multiplied component by component with the
// transformed weights, which makes (m + 2)^2 independent GEMMs [Cout x Cin] x [Cin x tiles]:
// F(2,3) does 16 / 36 = 1/2.25 and F(4,3) 36 / 144 = 1/4 of the direct convolution's multiplies.
//
// It is built from graph nodes, per band of tile rows:
//   "<name>/in.b<i>"        WinogradInputOp: x -> V [A*A, estride], V[e] = [Cin, Tpad]
//   "<name>/gemm.b<i>.e<e>" GemmOp (gemm_texel on CPUs, gemm_tiled on GPUs): M[e] = U[e] V[e]
//   "<name>/out.b<i>"       WinogradOutputOp: M -> the output rows of the band, with the bias,
//                           residual and activation fused
// U (the transformed weights, G g G^T, computed in double on the host) is one constant per
// component "<name>.weight.e<e>". Bands keep V and M within a byte budget (and one storage
// binding); the memory planner reuses them from one band and one convolution to the next.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "kernels/conv2d.h"

namespace pvn3d::kernels {

struct WinogradOptions {
  int tile = 4;  // m: 2 or 4
  GemmVariant gemm = GemmVariant::kAuto;
  size_t band_bytes = size_t{64} << 20;
};

// The tiling of one Winograd convolution: tiles, bands and the padded GEMM sizes.
struct WinogradTiling {
  int tile = 4;
  int64_t tiles_y = 0, tiles_x = 0;
  int64_t band_rows = 0;  // tile rows per band (the last band may have fewer)
  int64_t bands = 0;
  // Tiles of the band starting at tile row `row0`, and that count rounded up to 8 (the GEMM's
  // block of columns).
  int64_t tiles_in_band(int64_t row0) const;
  int64_t padded_tiles(int64_t row0) const;
};

// Bands so that V (A*A x Cin x tiles) and M (A*A x Cout x tiles) each stay within `band_bytes`
// (at least one tile row per band).
WinogradTiling plan_winograd(int tile, int64_t cin, int64_t cout, int64_t out_h, int64_t out_w,
                             size_t band_bytes);

// Elements per component in V or M: channels x padded tiles, rounded up to 64 floats so every
// component's view starts 256-byte aligned (the largest storage offset alignment in use).
int64_t winograd_component_stride(int64_t channels, int64_t padded_tiles);

class WinogradInputOp : public Op {
 public:
  WinogradInputOp(int tile, int64_t pad_h, int64_t pad_w, const WinogradTiling& tiling,
                  int64_t row0);
  std::string type() const override { return "winograd_input"; }
  // Input: x [Cin, H, W]. Output: V [A*A, component stride].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int tile_;
  int64_t pad_h_, pad_w_;
  WinogradTiling tiling_;
  int64_t row0_;
};

class WinogradOutputOp : public Op {
 public:
  WinogradOutputOp(int tile, int64_t cout, int64_t out_h, int64_t out_w, Activation act,
                   bool residual, const WinogradTiling& tiling, int64_t row0);
  std::string type() const override { return "winograd_output"; }
  // Inputs: M [A*A, component stride], packed bias [Coutpad], then the residual [Cout, Ho, Wo]
  // if any, then the PReLU slope [1] if any. Output: [Cout, Ho, Wo] (this band's rows).
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int tile_;
  int64_t cout_, out_h_, out_w_;
  Activation act_;
  bool residual_;
  WinogradTiling tiling_;
  int64_t row0_;
};

// The transformed weights U[e] = (G g G^T)[e] of a [Cout, Cin, 3, 3] weight, as (tile + 2)^2
// matrices [Cout, Cin] (row-major, e-major).
std::vector<float> winograd_weights(std::span<const float> weight, int64_t cout, int64_t cin,
                                    int tile);

// Adds the nodes listed above; see add_conv2d for the arguments. `p` must be 3x3, stride 1,
// dilation 1. Returns the output.
TensorId add_conv2d_winograd(Graph& g, const std::string& name, TensorId x, const Conv2dParams& p,
                             const Conv2dWeights& w, TensorId residual, TensorId into,
                             const WinogradOptions& options);

}  // namespace pvn3d::kernels
