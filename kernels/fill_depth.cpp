#include "kernels/fill_depth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

struct Push {
  uint32_t width, height;
  float max_depth;
  PVN3D_PUSH_FIELDS(Push, width, height, max_depth)
};

}  // namespace

FillDepthOp::FillDepthOp(float max_depth) : max_depth_(max_depth) {
  if (!(max_depth > 0) || !std::isfinite(max_depth))
    throw std::invalid_argument("fill_depth: max_depth must be positive and finite");
}

std::vector<TensorDesc> FillDepthOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "depth");
  expect_dtype(in[0], DType::kF32, "depth");
  expect_rank(in[0], 2, "depth [H, W]");
  expect_count_fits(in[0].shape.numel(), "depth");
  // fill_top loops down a column in one invocation (lavapipe ends loops after 65535).
  if (in[0].shape[0] > 60000) throw std::invalid_argument("depth has too many rows");
  return {in[0], in[0], in[0], i32({in[0].shape[1]})};
}

void FillDepthOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const BoundTensor &depth = in[0], &result = out[0], &a = out[1], &b = out[2], &top = out[3];
  const Push push{static_cast<uint32_t>(depth.desc.shape[1]),
                  static_cast<uint32_t>(depth.desc.shape[0]), max_depth_};
  const auto grid = grid_1d(uint64_t{push.width} * push.height, kLocal, rec.device().limits);
  const SpecConstants spec = SpecConstants().set(0, kLocal);
  auto morph = [&](const BoundTensor& src, const BoundTensor& dst, bool erode, int size, int mode) {
    const Pipeline& pipe =
        rec.pipeline(shaders::fill_morph,
                     SpecConstants(spec).set_bool(1, erode).set_int(2, size).set_int(3, mode));
    // MODE 0 never reads the top rows; any i32 tensor of the node stands in.
    const Binding bind[] = {Binding::read(src), Binding::read(top), Binding::write(dst)};
    rec.dispatch(pipe, bind, push, grid);
  };
  auto median = [&](const BoundTensor& src, const BoundTensor& dst, int mode) {
    const Binding bind[] = {Binding::read(src), Binding::read(top), Binding::write(dst)};
    rec.dispatch(rec.pipeline(shaders::fill_median, SpecConstants(spec).set_int(1, mode)), bind,
                 push, grid);
  };
  auto top_rows = [&](const BoundTensor& src) {
    const Binding bind[] = {Binding::read(src), Binding::write(top)};
    rec.dispatch(rec.pipeline(shaders::fill_top, spec), bind, push,
                 grid_1d(push.width, kLocal, rec.device().limits));
  };

  // The top rows are read (in MODE 0, not used) before the first fill_top writes them: give
  // them a defined value first so that no dispatch reads garbage, even unused.
  top_rows(depth);
  const Binding first[] = {Binding::read(depth), Binding::write(a)};
  rec.dispatch(rec.pipeline(shaders::fill_multiscale, spec), first, push, grid);  // s2
  morph(a, b, false, 5, 0);
  morph(b, a, true, 5, 0);  // s3: closing
  median(a, b, 0);          // s4
  top_rows(b);
  morph(b, a, false, 9, 2);  // s5
  top_rows(a);
  const BoundTensor* src = &a;
  const BoundTensor* dst = &b;
  for (int i = 0; i < 6; ++i) {
    morph(*src, *dst, false, 5, 1);
    std::swap(src, dst);
  }
  median(*src, *dst, 1);  // src: s7 before the median, dst: after
  const Binding last[] = {Binding::read(*src), Binding::read(*dst), Binding::read(top),
                          Binding::write(result)};
  rec.dispatch(rec.pipeline(shaders::fill_bilateral, spec), last, push, grid);
}

TensorId add_fill_depth(Graph& g, const std::string& name, TensorId depth, float max_depth) {
  return g.add(name, std::make_shared<FillDepthOp>(max_depth), {depth})[0];
}

namespace {

struct Image {
  int64_t h, w;
  std::vector<float> v;
  float& at(int64_t y, int64_t x) { return v[y * w + x]; }
  float at(int64_t y, int64_t x) const { return v[y * w + x]; }
};

// cv2.dilate / cv2.erode, the kernel given as offsets; outside pixels do not take part.
Image morph(const Image& s, const std::vector<std::pair<int, int>>& kernel, bool erode) {
  Image o = s;
  for (int64_t y = 0; y < s.h; ++y)
    for (int64_t x = 0; x < s.w; ++x) {
      float m =
          erode ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
      for (auto [dy, dx] : kernel) {
        const int64_t yy = y + dy, xx = x + dx;
        if (yy < 0 || yy >= s.h || xx < 0 || xx >= s.w) continue;
        m = erode ? std::min(m, s.at(yy, xx)) : std::max(m, s.at(yy, xx));
      }
      o.at(y, x) = m;
    }
  return o;
}

std::vector<std::pair<int, int>> full(int k) {
  std::vector<std::pair<int, int>> o;
  for (int dy = -k / 2; dy <= k / 2; ++dy)
    for (int dx = -k / 2; dx <= k / 2; ++dx)
      o.emplace_back(dy, dx);
  return o;
}

std::vector<std::pair<int, int>> cross(int k) {
  std::vector<std::pair<int, int>> o;
  for (int d = -k / 2; d <= k / 2; ++d) {
    o.emplace_back(0, d);
    if (d != 0) o.emplace_back(d, 0);
  }
  return o;
}

// cv2.medianBlur(., 5): replicated border.
Image median5(const Image& s) {
  Image o = s;
  std::vector<float> w(25);
  for (int64_t y = 0; y < s.h; ++y)
    for (int64_t x = 0; x < s.w; ++x) {
      for (int k = 0; k < 25; ++k)
        w[k] = s.at(std::clamp<int64_t>(y + k / 5 - 2, 0, s.h - 1),
                    std::clamp<int64_t>(x + k % 5 - 2, 0, s.w - 1));
      std::nth_element(w.begin(), w.begin() + 12, w.end());
      o.at(y, x) = w[12];
    }
  return o;
}

int64_t reflect101(int64_t v, int64_t n) {
  if (n == 1) return 0;
  if (v < 0) v = -v;
  if (v >= n) v = 2 * n - 2 - v;
  return v;
}

std::vector<int64_t> top_rows(const Image& s) {
  std::vector<int64_t> top(s.w, 0);
  for (int64_t x = 0; x < s.w; ++x)
    for (int64_t y = 0; y < s.h; ++y)
      if (s.at(y, x) > 0.01f) {
        top[x] = y;
        break;
      }
  return top;
}

}  // namespace

std::vector<float> fill_depth_reference(std::span<const float> depth, int64_t height, int64_t width,
                                        float max_depth) {
  const Image in{height, width, {depth.begin(), depth.end()}};
  Image s1 = in;
  for (float& v : s1.v)
    if (v > 0.01f) v = max_depth - v;
  auto band = [&](int which) {
    Image b = s1;
    for (size_t i = 0; i < b.v.size(); ++i) {
      const float d = in.v[i];
      const bool in_band = which == 0   ? (d > 0.01f && d <= 1.0f)
                           : which == 1 ? (d > 1.0f && d <= 2.0f)
                                        : d > 2.0f;
      b.v[i] = in_band ? s1.v[i] : 0.0f;
    }
    return b;
  };
  const Image far = morph(band(2), cross(3), false);
  const Image med = morph(band(1), cross(5), false);
  const Image near = morph(band(0), cross(7), false);
  Image s2 = s1;
  for (size_t i = 0; i < s2.v.size(); ++i) {
    if (far.v[i] > 0.01f) s2.v[i] = far.v[i];
    if (med.v[i] > 0.01f) s2.v[i] = med.v[i];
    if (near.v[i] > 0.01f) s2.v[i] = near.v[i];
  }
  const Image s3 = morph(morph(s2, full(5), false), full(5), true);
  Image s4 = s3;
  const Image m4 = median5(s3);
  for (size_t i = 0; i < s4.v.size(); ++i)
    if (s3.v[i] > 0.01f) s4.v[i] = m4.v[i];
  const auto top1 = top_rows(s4);
  const Image d9 = morph(s4, full(9), false);
  Image s5 = s4;
  for (int64_t y = 0; y < height; ++y)
    for (int64_t x = 0; x < width; ++x)
      if (!(s4.at(y, x) > 0.01f) && y >= top1[x]) s5.at(y, x) = d9.at(y, x);
  const auto top2 = top_rows(s5);
  Image s7 = s5;
  for (int it = 0; it < 6; ++it) {
    const Image d5 = morph(s7, full(5), false);
    for (int64_t y = 0; y < height; ++y)
      for (int64_t x = 0; x < width; ++x)
        if (s7.at(y, x) < 0.01f && y >= top2[x]) s7.at(y, x) = d5.at(y, x);
  }
  const Image m7 = median5(s7);
  std::vector<bool> valid(s7.v.size());
  for (int64_t y = 0; y < height; ++y)
    for (int64_t x = 0; x < width; ++x)
      valid[y * width + x] = s7.at(y, x) > 0.01f && y >= top2[x];
  for (size_t i = 0; i < s7.v.size(); ++i)
    if (valid[i]) s7.v[i] = m7.v[i];
  Image out = s7;
  for (int64_t y = 0; y < height; ++y)
    for (int64_t x = 0; x < width; ++x) {
      if (!valid[y * width + x]) continue;
      const double v = s7.at(y, x);
      double sum = 0, wsum = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          if (dx * dx + dy * dy > 4) continue;
          const double s = s7.at(reflect101(y + dy, height), reflect101(x + dx, width));
          const double w = std::exp(-(dx * dx + dy * dy) / (2.0 * 2.0 * 2.0) -
                                    (s - v) * (s - v) / (2.0 * 0.5 * 0.5));
          sum += w * s;
          wsum += w;
        }
      out.at(y, x) = static_cast<float>(sum / wsum);
    }
  for (float& v : out.v)
    if (v > 0.01f) v = max_depth - v;
  return out.v;
}

}  // namespace pvn3d::kernels
