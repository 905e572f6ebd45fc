#include "kernels/sample_points.h"

#include <algorithm>
#include <array>
#include <memory>
#include <numeric>
#include <random>

#include "kernels/scan.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 128;
}

SamplePointsOp::SamplePointsOp(int64_t n, int min_points) : n_(n), min_points_(min_points) {
  if (n < 1) throw std::invalid_argument("sample_points: N must be >= 1");
  if (min_points < 0) throw std::invalid_argument("sample_points: min_points must be >= 0");
}

std::vector<TensorDesc> SamplePointsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "xyz, order");
  expect_dtype(in[0], DType::kF32, "xyz");
  if (in[0].shape.rank() != 3 || in[0].shape[0] != 3)
    throw std::invalid_argument("xyz must be [3, H, W], got " + in[0].str());
  const int64_t pixels = in[0].shape.numel_from(1);
  expect_count_fits(3 * pixels, "xyz");
  expect_desc(in[1], i32({pixels}), "order");
  if (scan_blocks(pixels) > 60000) throw std::invalid_argument("the image is too large");
  const TensorDesc per_pixel = i32({pixels});
  return {i32({n_}), per_pixel, i32({kSampleInfoWords}),       per_pixel, per_pixel,
          per_pixel, per_pixel, i32({scan_blocks(pixels) + 1})};
}

void SamplePointsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                            const std::vector<BoundTensor>& out) const {
  const BoundTensor &xyz = in[0], &order = in[1];
  const BoundTensor &choose = out[0], &member = out[1], &info = out[2];
  // Scratch. `flags` holds what a scan counts, `ranks` what it produced (the ranks of the valid
  // pixels, then the positions of the order entries, then the output positions), `pixel_of` the
  // pixel of each valid rank, `selected` the chosen ranks, `sums` the scan's block sums.
  const BoundTensor &flags = out[3], &ranks = out[4], &pixel_of = out[5], &selected = out[6],
                    &sums = out[7];
  const int64_t pixels = xyz.desc.shape.numel_from(1);
  struct Push {
    uint32_t pixels, n, min_points, blocks;
    PVN3D_PUSH_FIELDS(Push, pixels, n, min_points, blocks)
  } push{static_cast<uint32_t>(pixels), static_cast<uint32_t>(n_),
         static_cast<uint32_t>(min_points_), static_cast<uint32_t>(scan_blocks(pixels))};
  const DeviceLimits& lim = rec.device().limits;
  const auto grid = grid_1d(pixels, kLocal, lim);
  const SpecConstants spec = SpecConstants().set(0, kLocal);
  auto flags_pipe = [&](uint32_t mode) -> const Pipeline& {
    return rec.pipeline(shaders::sample_flags, SpecConstants(spec).set(1, mode));
  };

  // Ranks of the valid pixels and M (the info is not read in mode 0; xyz stands in for it).
  const Binding valid[] = {Binding::read(xyz), Binding::read(xyz), Binding::write(flags)};
  rec.dispatch(flags_pipe(0), valid, push, grid);
  record_exclusive_scan(rec, flags, ranks, sums, pixels);
  const Binding scatter[] = {Binding::read(flags),     Binding::read(ranks),
                             Binding::read(sums),      Binding::write(pixel_of),
                             Binding::write(selected), Binding::write(member),
                             Binding::write(info)};
  rec.dispatch(rec.pipeline(shaders::sample_scatter, spec), scatter, push, grid);
  // M > N: the first N order entries below M choose the subset.
  const Binding in_range[] = {Binding::read(order), Binding::read(info), Binding::write(flags)};
  rec.dispatch(flags_pipe(1), in_range, push, grid);
  record_exclusive_scan(rec, flags, ranks, sums, pixels);
  const Binding mark[] = {Binding::read(order), Binding::read(ranks), Binding::read(info),
                          Binding::write(selected)};
  rec.dispatch(rec.pipeline(shaders::sample_mark, spec), mark, push, grid);
  record_exclusive_scan(rec, selected, ranks, sums, pixels);
  const Binding emit[] = {Binding::read(pixel_of), Binding::read(selected), Binding::read(ranks),
                          Binding::read(info),     Binding::write(choose),  Binding::write(member)};
  rec.dispatch(rec.pipeline(shaders::sample_emit, spec), emit, push,
               grid_1d(std::max<int64_t>(pixels, n_), kLocal, lim));
}

SampledPoints add_sample_points(Graph& g, const std::string& name, TensorId xyz, TensorId order,
                                int64_t n, int min_points) {
  auto o = g.add(name, std::make_shared<SamplePointsOp>(n, min_points), {xyz, order});
  return {o[0], o[1], o[2]};
}

std::vector<int32_t> random_sample_order(int64_t pixels, uint32_t seed) {
  std::vector<int32_t> order(pixels);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(seed);
  for (int64_t i = pixels - 1; i > 0; --i) {
    std::uniform_int_distribution<int64_t> pick(0, i);
    std::swap(order[i], order[pick(rng)]);
  }
  return order;
}

SampledReference sample_points_reference(std::span<const float> xyz, std::span<const int32_t> order,
                                         int64_t n, int min_points) {
  const int64_t pixels = static_cast<int64_t>(xyz.size() / 3);
  std::vector<int32_t> valid;
  for (int64_t i = 0; i < pixels; ++i)
    if (xyz[2 * pixels + i] > 0) valid.push_back(static_cast<int32_t>(i));
  const int64_t m = static_cast<int64_t>(valid.size());
  SampledReference r;
  r.info = {static_cast<int32_t>(m), m < min_points ? 1 : 0, static_cast<int32_t>(n), min_points};
  r.member.assign(pixels, 0);
  r.choose.assign(n, 0);
  if (m > n) {
    std::vector<bool> keep(m, false);
    int64_t taken = 0;
    for (int64_t i = 0; i < pixels && taken < n; ++i) {
      if (order[i] < m) {
        keep[order[i]] = true;
        ++taken;
      }
    }
    int64_t k = 0;
    for (int64_t r2 = 0; r2 < m; ++r2) {
      if (!keep[r2]) continue;
      r.choose[k++] = valid[r2];
      r.member[valid[r2]] = 1;
    }
  } else if (m > 0) {
    for (int64_t k = 0; k < n; ++k) {
      r.choose[k] = valid[k % m];
      r.member[valid[k % m]] += 1;
    }
  }
  return r;
}

}  // namespace pvn3d::kernels
