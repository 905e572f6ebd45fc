#include "kernels/ball_query.h"

#include <memory>
#include <stdexcept>

#include "kernels/point_checks.h"
#include "kernels/shader_library.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;
// Lavapipe's budget of loop iterations per invocation (see shaders/ball_query.comp); the scan
// takes N / 4 of them and the padding at most sum nsample.
constexpr int64_t kCpuLoopBudget = 65535;

}  // namespace

BallQueryOp::BallQueryOp(std::vector<BallQueryScale> scales) : scales_(std::move(scales)) {
  if (scales_.empty() || scales_.size() > kBallQueryMaxScales)
    throw std::invalid_argument("ball_query takes 1 to " + std::to_string(kBallQueryMaxScales) +
                                " scales, got " + std::to_string(scales_.size()));
  for (size_t s = 0; s < scales_.size(); ++s) {
    const std::string what = "ball_query scale " + std::to_string(s);
    if (!(scales_[s].radius > 0))
      throw std::invalid_argument(what + ": the radius must be positive");
    if (scales_[s].nsample < 1) throw std::invalid_argument(what + ": nsample must be >= 1");
    total_ += scales_[s].nsample;
  }
}

std::vector<TensorDesc> BallQueryOp::infer(const std::vector<TensorDesc>& in) const {
  if (in.size() != 2)
    throw std::invalid_argument("takes 2 inputs (xyz, centres), got " + std::to_string(in.size()));
  require_xyz(in[0], "input xyz");
  require_xyz(in[1], "input centres");
  const int64_t n = in[0].shape[1], npoint = in[1].shape[1];
  to_u32(3 * n, "3 x N");
  to_u32(npoint * total_, "npoint x sum nsample");
  to_u32(n + total_, "N + sum nsample");
  return {i32({npoint, total_})};
}

void BallQueryOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const int64_t n = in[0].desc.shape[1], npoint = in[1].desc.shape[1];
  if (rec.device().is_cpu() && (n + 3) / 4 + total_ + 8 > kCpuLoopBudget)
    throw std::invalid_argument("ball_query over N = " + std::to_string(n) +
                                " points exceeds a CPU driver's budget of " +
                                std::to_string(kCpuLoopBudget) + " loop iterations per invocation");
  for (int i = 0; i < 2; ++i)
    if (!rec.texel_buffer_fits(VK_FORMAT_R32_SFLOAT,
                               static_cast<uint64_t>(in[i].desc.shape.numel())))
      throw std::invalid_argument(std::string(i ? "centres" : "xyz") + " " + in[i].desc.str() +
                                  " is larger than this device's texel buffers");
  struct Push {
    uint32_t n, npoint, total, pad;
    float radius2[4];
    uint32_t nsample[4];
    uint32_t offset[4];
  } push{};
  push.n = static_cast<uint32_t>(n);
  push.npoint = static_cast<uint32_t>(npoint);
  push.total = static_cast<uint32_t>(total_);
  const std::vector<int64_t> offsets = ball_query_offsets(scales_);
  for (size_t s = 0; s < scales_.size(); ++s) {
    push.radius2[s] = scales_[s].radius * scales_[s].radius;  // float32, as the official kernel
    push.nsample[s] = static_cast<uint32_t>(scales_[s].nsample);
    push.offset[s] = static_cast<uint32_t>(offsets[s]);
  }
  SpecConstants spec;
  spec.set(0, kLocal).set(1, static_cast<uint32_t>(scales_.size()));
  const Pipeline& pipe = rec.pipeline(shader_code("ball_query"), spec);
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::texel_read(in[1], VK_FORMAT_R32_SFLOAT),
                              Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push,
               grid_1d(static_cast<uint64_t>(npoint), kLocal, rec.device().limits));
}

std::vector<int64_t> ball_query_offsets(std::span<const BallQueryScale> scales) {
  std::vector<int64_t> offsets;
  int64_t o = 0;
  for (const BallQueryScale& s : scales) {
    offsets.push_back(o);
    o += s.nsample;
  }
  return offsets;
}

TensorId add_ball_query(Graph& g, const std::string& name, TensorId xyz, TensorId centres,
                        std::vector<BallQueryScale> scales) {
  return g.add1(name, std::make_shared<BallQueryOp>(std::move(scales)), {xyz, centres});
}

std::vector<int32_t> ball_query_reference(std::span<const float> xyz, int64_t n,
                                          std::span<const float> centres, int64_t npoint,
                                          std::span<const BallQueryScale> scales) {
  const std::vector<int64_t> offsets = ball_query_offsets(scales);
  int64_t total = 0;
  for (const BallQueryScale& s : scales)
    total += s.nsample;
  std::vector<int32_t> idx(static_cast<size_t>(npoint * total), 0);
  for (size_t s = 0; s < scales.size(); ++s) {
    const float r2 = scales[s].radius * scales[s].radius;
    for (int64_t j = 0; j < npoint; ++j) {
      const float cx = centres[j], cy = centres[npoint + j], cz = centres[2 * npoint + j];
      int32_t* row = idx.data() + j * total + offsets[s];
      int64_t count = 0;
      for (int64_t k = 0; k < n && count < scales[s].nsample; ++k) {
        const float dx = cx - xyz[k], dy = cy - xyz[n + k], dz = cz - xyz[2 * n + k];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < r2) {
          if (count == 0)
            for (int64_t l = 0; l < scales[s].nsample; ++l)
              row[l] = static_cast<int32_t>(k);
          row[count++] = static_cast<int32_t>(k);
        }
      }
    }
  }
  return idx;
}

}  // namespace pvn3d::kernels
