// mean_shift: PVN3D's mean-shift (MeanShiftTorch, docs/pvn3d-notes.md 6.1) on many independent
// problems at once. The votes are B batches of N slots ([B, N, 4] xyzw, gather_votes); the
// groups of group_by_label split every batch into problems: problem (b, g) is the votes in slots
// [offsets[g], offsets[g+1]) of batch b. For the centre votes B = 1 and a group is a class (or
// an instance); for the keypoint votes B = K, one batch per keypoint.
//
// Per problem: every vote is a seed (C = A); each iteration C_i <- sum_j w_ij A_j / sum_j w_ij,
// w_ij = exp(-0.5 (|C_i - A_j| / bw)^2); stop when the largest shift is below the tolerance
// (bw * 1e-3) or after max_iterations. The mode is C[i*], i* the original vote with the most
// votes within bw of it (lowest slot on ties); the inliers are the votes within bw of A[i*].
//
// Outputs:
//   0 modes    [B, groups, 4] f32  xyz of the mode, w = the problem's vote count (0: empty)
//   1 seeds    [B, N, 4] f32       converged seeds, slot order
//   2 density  [B, N] i32          votes within bw of each original vote
//   3 inliers  [B, N] i32          1 for the inliers of the slot's problem, 0 otherwise
//   4 state    [B, groups, 8] i32  scratch; word 3 is the number of iterations run
//
// Everything is recorded once: the init dispatch, max_iterations dispatches of one iteration each
// (seeds of converged problems skip their work, so the dispatches after convergence cost only
// their launch), then three dispatches for the modes. An empty problem costs nothing but its
// state checks. bench/RESULTS.md has the measurements behind this schedule, and why one
// workgroup looping over the iterations is not an option on lavapipe: gallivm ends every loop of
// an invocation once that invocation has run 65535 loop iterations in all, silently; the
// dispatches here are sized so that no invocation comes near it.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

// Which seeds iterate. kAll is PVN3D's MeanShiftTorch: every vote is a seed, all move until the
// largest shift is below the tolerance. kDensest moves only the seed of the densest original
// vote, the one whose converged position is the mode, and stops when its own shift is below the
// tolerance: the modes and inliers need nothing else, at a fraction of the cost (O(n) instead of
// O(n^2) per iteration). Its mode differs from kAll's by the distance the official rule lets the
// seed travel while other seeds are still moving: micrometres on PVN3D-like votes
// (tests/conformance/mean_shift_test.cpp measures it). The other seeds stay at their votes.
enum class MeanShiftSeeds { kAll, kDensest };

struct MeanShiftOptions {
  float bandwidth = 0.08f;
  int max_iterations = 300;
  // Stop when the largest shift is below this; 0 means bandwidth * 1e-3 (PVN3D's rule).
  float tolerance = 0.0f;
  MeanShiftSeeds seeds = MeanShiftSeeds::kAll;
  // Workgroups of the grid-stride dispatches; 0: one block of 4 seeds per invocation on GPUs, at
  // most 64 workgroups on CPU devices (a launched workgroup costs time there even when it has
  // nothing to do, and a few dozen keep every core busy). Never fewer than keep each invocation
  // within lavapipe's loop budget.
  uint32_t max_workgroups = 0;

  float resolved_tolerance() const { return tolerance > 0 ? tolerance : bandwidth * 1e-3f; }
};

class MeanShiftOp : public Op {
 public:
  explicit MeanShiftOp(MeanShiftOptions options);
  std::string type() const override { return "mean_shift"; }
  size_t num_outputs() const override { return 5; }
  // Inputs: votes [B, N, 4] f32, offsets [groups + 1] i32, slot_group [N] i32.
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
  double flops(const std::vector<TensorDesc>& in,
               const std::vector<TensorDesc>& out) const override;

 private:
  MeanShiftOptions options_;
};

struct MeanShiftTensors {
  TensorId modes, seeds, density, inliers, state;
};

MeanShiftTensors add_mean_shift(Graph& g, const std::string& name, TensorId votes, TensorId offsets,
                                TensorId slot_group, const MeanShiftOptions& options = {});

// The word of the state output that counts iterations.
constexpr int kMeanShiftStateWords = 8;
constexpr int kMeanShiftIterationsWord = 3;

struct MeanShiftReference {
  std::vector<float> modes;  // [B, groups, 4]
  std::vector<float> seeds;  // [B, N, 4]
  std::vector<int32_t> density, inliers;
  std::vector<int32_t> iterations;  // [B, groups]
};

// Plain loops, double sums; the density and inlier decisions use the same float |d|^2 < bw^2
// test as the shaders, so they match exactly.
MeanShiftReference mean_shift_reference(std::span<const float> votes, int64_t batches, int64_t n,
                                        std::span<const int32_t> offsets,
                                        const MeanShiftOptions& options);

// |a - b|^2 in float, in the order the shaders compute it (no fused multiply-add).
float distance2_f32(const float* a, const float* b);

}  // namespace pvn3d::kernels
