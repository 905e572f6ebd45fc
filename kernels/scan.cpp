#include "kernels/scan.h"

#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = kScanBlock / 4;
}

void record_exclusive_scan(OpRecorder& rec, const BoundTensor& in, const BoundTensor& out,
                           const BoundTensor& sums, int64_t n) {
  struct CountPush {
    uint32_t n;
    PVN3D_PUSH_FIELDS(CountPush, n)
  } count{static_cast<uint32_t>(n)};
  struct BlocksPush {
    uint32_t blocks;
    PVN3D_PUSH_FIELDS(BlocksPush, blocks)
  } blocks{static_cast<uint32_t>(scan_blocks(n))};
  const SpecConstants spec = SpecConstants().set(0, kLocal);
  const Binding pass1[] = {Binding::read(in), Binding::write(sums)};
  rec.dispatch(rec.pipeline(shaders::scan_blocks, spec), pass1, count, {blocks.blocks, 1, 1});
  const Binding pass2[] = {Binding::read_write(sums)};
  rec.dispatch(rec.pipeline(shaders::scan_sums, SpecConstants()), pass2, blocks, {1, 1, 1});
  const Binding pass3[] = {Binding::read(in), Binding::read(sums), Binding::write(out)};
  rec.dispatch(rec.pipeline(shaders::scan_apply, spec), pass3, count, {blocks.blocks, 1, 1});
}

std::vector<TensorDesc> ScanOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "values");
  expect_dtype(in[0], DType::kI32, "values");
  expect_rank(in[0], 1, "values [n]");
  // scan_sums loops once per block in one invocation (lavapipe ends loops after 65535).
  if (scan_blocks(in[0].shape[0]) > 60000)
    throw std::invalid_argument("values has more elements than one scan supports");
  return {in[0], i32({scan_blocks(in[0].shape[0]) + 1})};
}

void ScanOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                    const std::vector<BoundTensor>& out) const {
  record_exclusive_scan(rec, in[0], out[0], out[1], in[0].desc.shape[0]);
}

std::vector<int32_t> exclusive_scan_reference(std::span<const int32_t> values) {
  std::vector<int32_t> out(values.size());
  int32_t running = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    out[i] = running;
    running += values[i];
  }
  return out;
}

}  // namespace pvn3d::kernels
