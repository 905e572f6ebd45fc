// Y = act(W X + b), the contract of gemm_tiled.comp (X: K x N, Wt: K x Mpad packed, bias: Mpad,
// Y: M x N), with no shared memory: the W fragment is shared between lanes by subgroup shuffles.
//
// A workgroup of 64 invocations computes 8 rows x 512 columns of Y; each invocation owns 8 rows x
// 8 columns (two vec4 of X per k, read straight from memory, consecutive lanes on consecutive
// columns). All lanes of a subgroup need the same 8 W values per k, so instead of each lane
// loading them (or staging them in shared memory behind barriers), a subgroup of S lanes loads the
// 8 x (S / 8) values of the next S / 8 k's with one float per lane, and each lane reads the value
// for (k, row) from the lane that loaded it with subgroupShuffle. Each shuffled value feeds 8
// FMAs: a shuffle issues at a quarter to a half of the fp32 FMA rate on NVIDIA GPUs (CUDA C++
// Programming Guide, arithmetic instruction throughput: 32 shuffles against 64 to 128 FMAs per
// clock and SM), so fewer columns per lane would make the shuffles the bound.
//
// The subgroup size is read from gl_SubgroupSize, never assumed (8 on lavapipe, 4 with
// LP_NATIVE_VECTOR_WIDTH=128, 32 on NVIDIA, 32 or 64 on AMD, up to 128 on Adreno). Every size is
// a power of two; one lane segment is min(S, 64) lanes: a subgroup wider than the workgroup holds
// the whole workgroup. Below 8 lanes one load per lane cannot cover the 8 rows, so there each lane
// reads its W values itself (a second K loop, no shuffles). The host offers this shader only where
// compute shaders have the basic and shuffle subgroup operations (kernels/gemm.cpp).
//
// Every lane runs the K loop, also lanes past N: a shuffle must not read an inactive lane.
// Loop budget (docs/developing.md): the row loops are unrolled; the group runs both K loops, at
// most (K + 1) + 2K (shuffled, S / 8 k's per round) and K + 1 (direct): 4K + 2.
#version 450
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x = 64) in;
layout(constant_id = 0) const bool RELU = false;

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

const uint WORKGROUP = 64;
const uint TM = 8;  // rows of Y per workgroup (and per invocation)
const uint TN = 8;  // columns of Y per invocation

vec4 load_x(uint k, uint n) {
  const uint base = k * p.N + n;
  if (n + 3 < p.N) return vec4(float(x[base]), float(x[base + 1]), float(x[base + 2]), float(x[base + 3]));
  vec4 v = vec4(0.0);
  if (n + 0 < p.N) v.x = float(x[base]);
  if (n + 1 < p.N) v.y = float(x[base + 1]);
  if (n + 2 < p.N) v.z = float(x[base + 2]);
  return v;
}

void main() {
  const uint m_base = gl_WorkGroupID.y * TM;  // < M <= Mpad, a multiple of 8: rows all in Wt
  const uint n = gl_GlobalInvocationID.x * TN;
  const uint segment = min(gl_SubgroupSize, WORKGROUP);
  const uint lane = gl_SubgroupInvocationID & (segment - 1);
  const uint first = gl_SubgroupInvocationID - lane;  // the segment's first lane

  vec4 acc0[TM];  // row m_base + i, columns n..n+3
  vec4 acc1[TM];  // columns n+4..n+7
  [[unroll]] for (uint i = 0; i < TM; ++i) {
    acc0[i] = vec4(float(bias[m_base + i]));
    acc1[i] = acc0[i];
  }

  if (segment >= TM) {
    const uint kstep = segment / TM;  // k's per shuffle round, a power of two >= 1
    for (uint k0 = 0; k0 < p.K; k0 += kstep) {
      // This lane loads W for k = k0 + lane / 8, row m_base + lane % 8 (zero past K).
      const uint kl = k0 + lane / TM;
      const float w_mine = kl < p.K ? float(wt[kl * p.Mpad + m_base + lane % TM]) : 0.0;
      const uint kend = min(kstep, p.K - k0);  // the same in every lane: uniform control flow
      for (uint kk = 0; kk < kend; ++kk) {
        const vec4 x0 = load_x(k0 + kk, n);
        const vec4 x1 = load_x(k0 + kk, n + 4);
        [[unroll]] for (uint i = 0; i < TM; ++i) {
          const float w = subgroupShuffle(w_mine, first + kk * TM + i);
          acc0[i] += w * x0;
          acc1[i] += w * x1;
        }
      }
    }
  } else {
    for (uint k = 0; k < p.K; ++k) {
      const vec4 x0 = load_x(k, n);
      const vec4 x1 = load_x(k, n + 4);
      const uint wbase = k * p.Mpad + m_base;
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const float w = float(wt[wbase + i]);
        acc0[i] += w * x0;
        acc1[i] += w * x1;
      }
    }
  }

  [[unroll]] for (uint i = 0; i < TM; ++i) {
    const uint m = m_base + i;
    if (m >= p.M) break;
    vec4 v0 = acc0[i], v1 = acc1[i];
    if (RELU) {
      v0 = max(v0, vec4(0.0));
      v1 = max(v1, vec4(0.0));
    }
    const uint row = m * p.N;
    [[unroll]] for (uint c = 0; c < 4; ++c) {
      if (n + c < p.N) y[row + n + c] = STORE(v0[c]);
      if (n + 4 + c < p.N) y[row + n + 4 + c] = STORE(v1[c]);
    }
  }
}
