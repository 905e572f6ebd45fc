// Exclusive prefix sum of an i32 vector, in three dispatches (block sums, one invocation over
// the block sums, block scans), for the ops that compact or rank points (sample_points). The
// helper records into another op; ScanOp wraps it for the conformance test.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

// Values per block of the first and last pass.
constexpr int64_t kScanBlock = 1024;
inline int64_t scan_blocks(int64_t n) {
  return (n + kScanBlock - 1) / kScanBlock;
}

// out = exclusive scan of in (both [n] i32); sums must hold scan_blocks(n) + 1 values and ends
// with the total at index scan_blocks(n).
void record_exclusive_scan(OpRecorder& rec, const BoundTensor& in, const BoundTensor& out,
                           const BoundTensor& sums, int64_t n);

// Inputs: values [n] i32. Outputs: 0 the scan [n] i32, 1 the block sums [blocks + 1] i32 (the
// last is the total).
class ScanOp : public Op {
 public:
  std::string type() const override { return "exclusive_scan"; }
  size_t num_outputs() const override { return 2; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

std::vector<int32_t> exclusive_scan_reference(std::span<const int32_t> values);

}  // namespace pvn3d::kernels
