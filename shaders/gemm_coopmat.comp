// Y = act(W X + b), the contract of gemm_tiled.comp (X: K x N, Wt: K x Mpad packed, bias: Mpad,
// Y: M x N, stored as features: fp32, or fp16 in the _fp16 build, shaders/include/precision.glsl),
// on the tensor cores of GL_NV_cooperative_matrix (VK_NV_cooperative_matrix).
//
// PRECISION: X and W are rounded to fp16 while they are staged in shared memory (the matrix
// units multiply fp16 x fp16; in the _fp16 build they are half already), products are
// accumulated in fp32 and Y is stored like the features. So the fp32 build is not an fp32 GEMM:
// the host offers it only for f16 features or when GemmOptions::allow_fp16_operands says the
// plan allows fp16 operands (kernels/gemm.h), and only on a device that lists an
// fp16 x fp16 -> fp32 shape (DeviceInfo::coopmat_shapes).
//
// The matrix shape TM x TN x TK comes from specialisation constants, one the device lists
// (16 x 16 x 16 or 16 x 8 x 16 on NVIDIA). A workgroup of WORKGROUP invocations (4 subgroups)
// computes a (2 TM) x (2 TN) tile of Y as 2 x 2 matrices, one per subgroup (a device that makes
// fewer subgroups of it takes the matrices in passes). For each TK-deep slice of K, every
// invocation stages the slice of W (as A, column-major in shared memory) and of X (as B,
// row-major) converted to fp16, with zeros past M, N and K, so that edge tiles need no special
// case; then each subgroup multiplies and accumulates. At the end the accumulators go through
// shared memory (fp32) so that only the M x N part is written, with the bias and ReLU.
// Loads and stores are at offsets and strides that are multiples of 16 bytes for every shape the
// host picks (multiples of 8 fp16 or 4 fp32 elements), as VK_NV_cooperative_matrix requires.
#version 450
#extension GL_NV_cooperative_matrix : require
#extension GL_KHR_memory_scope_semantics : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

// The host sets local_size_x (4 subgroups: kernels/gemm.cpp gemm_coopmat_workgroup).
layout(local_size_x = 128, local_size_x_id = 0) in;
layout(constant_id = 1) const bool RELU = false;
layout(constant_id = 2) const uint TM = 16;
layout(constant_id = 3) const uint TN = 16;
layout(constant_id = 4) const uint TK = 16;
const uint WORKGROUP = gl_WorkGroupSize.x;

layout(binding = 0) readonly buffer X { feature_t x[]; };
layout(binding = 1) readonly buffer Wt { feature_t wt[]; };
layout(binding = 2) readonly buffer Bias { feature_t bias[]; };
layout(binding = 3) writeonly buffer Y { feature_t y[]; };

layout(push_constant) uniform Push {
  uint M;
  uint N;
  uint K;
  uint Mpad;
} p;

const uint BM = 2 * TM;  // rows of Y per workgroup
const uint BN = 2 * TN;  // columns of Y per workgroup

shared float16_t a_tile[TK * BM];  // a_tile[k * BM + m]: A = W slice, column-major, stride BM
shared float16_t b_tile[TK * BN];  // b_tile[k * BN + n]: B = X slice, row-major, stride BN
shared float c_tile[BM * BN];      // c_tile[m * BN + n]

const uint BLOCKS = 4;  // the 2 x 2 matrices of a tile

void main() {
  const uint m_base = gl_WorkGroupID.y * BM;
  const uint n_base = gl_WorkGroupID.x * BN;
  const uint tid = gl_LocalInvocationID.x;
  // The host sizes the workgroup as 4 subgroups; a device that makes fewer of it takes the
  // matrices in passes (block = subgroup + pass * subgroups), re-staging the operands per pass.
  // Passes, K slices and barriers are the same for the whole workgroup.
  const uint passes = (BLOCKS + gl_NumSubgroups - 1) / gl_NumSubgroups;
  for (uint pass = 0; pass < passes; ++pass) {
    const uint block = gl_SubgroupID + pass * gl_NumSubgroups;  // uniform in the subgroup
    const uint mi = block / 2, ni = block % 2;
    fcoopmatNV<32, gl_ScopeSubgroup, TM, TN> acc = fcoopmatNV<32, gl_ScopeSubgroup, TM, TN>(0.0);
    for (uint k0 = 0; k0 < p.K; k0 += TK) {
      for (uint e = tid; e < TK * BM; e += WORKGROUP) {
        const uint k = k0 + e / BM, m = m_base + e % BM;
        a_tile[e] = float16_t(k < p.K && m < p.Mpad ? float(wt[k * p.Mpad + m]) : 0.0);
      }
      for (uint e = tid; e < TK * BN; e += WORKGROUP) {
        const uint k = k0 + e / BN, n = n_base + e % BN;
        b_tile[e] = float16_t(k < p.K && n < p.N ? float(x[k * p.N + n]) : 0.0);
      }
      barrier();
      if (block < BLOCKS) {
        fcoopmatNV<16, gl_ScopeSubgroup, TM, TK> a;
        fcoopmatNV<16, gl_ScopeSubgroup, TK, TN> b;
        coopMatLoadNV(a, a_tile, mi * TM, BM, true);
        coopMatLoadNV(b, b_tile, ni * TN, BN, false);
        acc = coopMatMulAddNV(a, b, acc);
      }
      barrier();
    }
    if (block < BLOCKS) coopMatStoreNV(acc, c_tile, mi * TM * BN + ni * TN, BN, false);
  }
  barrier();
  for (uint e = tid; e < BM * BN; e += WORKGROUP) {
    const uint m = m_base + e / BN, n = n_base + e % BN;
    if (m < p.M && n < p.N) {
      float v = c_tile[e] + float(bias[m]);
      if (RELU) v = max(v, 0.0);
      y[m * p.N + n] = STORE(v);
    }
  }
}
