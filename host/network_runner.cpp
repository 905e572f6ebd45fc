#include "host/network_runner.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "host/io/file_error.h"
#include "host/network.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d {

namespace {

std::string shape_text(const std::vector<int64_t>& s) {
  std::string t = "[";
  for (size_t i = 0; i < s.size(); ++i)
    t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

// The shape without leading 1s beyond `rank` dimensions ([1, 3, H, W] -> [3, H, W]).
std::vector<int64_t> squeezed(std::vector<int64_t> s, size_t rank) {
  while (s.size() > rank && s.front() == 1)
    s.erase(s.begin());
  return s;
}

class Reader {
 public:
  Reader(const SafetensorsFile& f, std::string source) : f_(f), source_(std::move(source)) {}

  const SafetensorsTensor& get(const std::string& name) const {
    const SafetensorsTensor* t = f_.find(name);
    if (!t) throw FileError(source_, "no tensor '" + name + "' (" + layout_hint() + ")");
    return *t;
  }

  // F32 values, finite, with the shape `want` once leading 1s are dropped.
  std::vector<float> floats(const std::string& name, const std::vector<int64_t>& want,
                            const std::string& meaning) const {
    const SafetensorsTensor& t = get(name);
    if (t.dtype != SafetensorsDType::kF32)
      throw FileError(source_, "tensor '" + name + "' must be F32 (float32)");
    if (squeezed(t.shape, want.size()) != want)
      throw FileError(source_, "tensor '" + name + "' is " + shape_text(t.shape) + ", expected " +
                                   shape_text(want) + " (" + meaning + ")");
    std::vector<float> v = t.to_f32();
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw FileError(source_, "tensor '" + name + "' holds a NaN or infinite value at element " +
                                     std::to_string(i));
    return v;
  }

  std::string layout_hint() const {
    return "inputs are rgb, cloud, choose (channel-major) or rgb, cld_rgb_nrm, choose (PVN3D's "
           "layout)";
  }
  const std::string& source() const { return source_; }

 private:
  const SafetensorsFile& f_;
  std::string source_;
};

const std::vector<std::string>& output_names(TensorLayout layout) {
  static const std::vector<std::string> ours = {"seg", "kp", "ctr"};
  static const std::vector<std::string> official = {"pred_rgbd_seg", "pred_kp_of", "pred_ctr_of"};
  return layout == TensorLayout::kOfficial ? official : ours;
}

}  // namespace

NetworkRun run_network(Context& ctx, const Model& model, const SafetensorsFile& inputs,
                       const std::string& source) {
  const Reader in(inputs, source);
  NetworkRun run;
  const bool official = inputs.find("cld_rgb_nrm") != nullptr;
  if (official && inputs.find("cloud"))
    throw FileError(source, "holds both 'cloud' and 'cld_rgb_nrm': give one layout");
  run.layout = official ? TensorLayout::kOfficial : TensorLayout::kChannelMajor;
  NetworkConfig c = model.config;
  const int64_t channels = 3 + c.pointnet.input_features;

  // The point count comes from the cloud.
  const SafetensorsTensor& cloud_t = in.get(official ? "cld_rgb_nrm" : "cloud");
  const std::vector<int64_t> cs = squeezed(cloud_t.shape, 2);
  if (cs.size() != 2 || cs[official ? 1 : 0] != channels)
    throw FileError(source, "tensor '" + cloud_t.name + "' is " + shape_text(cloud_t.shape) +
                                ", expected " +
                                (official ? "[1, N, " + std::to_string(channels) + "]"
                                          : "[" + std::to_string(channels) + ", N]") +
                                " (x, y, z in metres, colours 0-255, normals)");
  const int64_t n = cs[official ? 0 : 1];
  if (n < c.pointnet.sa.front().npoint || n > max_points(model.input))
    throw FileError(source, "tensor '" + cloud_t.name + "' holds " + std::to_string(n) +
                                " points; this model takes " +
                                std::to_string(c.pointnet.sa.front().npoint) + " to " +
                                std::to_string(max_points(model.input)));
  c.num_points = static_cast<int>(n);
  run.num_points = c.num_points;
  std::vector<float> cloud =
      in.floats(cloud_t.name,
                official ? std::vector<int64_t>{n, channels} : std::vector<int64_t>{channels, n},
                "the point cloud");
  if (official) {  // [N, C] -> [C, N]
    std::vector<float> t(cloud.size());
    for (int64_t p = 0; p < n; ++p)
      for (int64_t k = 0; k < channels; ++k)
        t[k * n + p] = cloud[p * channels + k];
    cloud.swap(t);
  }
  const std::vector<float> rgb =
      in.floats("rgb", {3, c.height, c.width}, "colours 0-255 in the model's channel order");

  const SafetensorsTensor& choose_t = in.get("choose");
  if (choose_t.dtype != SafetensorsDType::kI32 && choose_t.dtype != SafetensorsDType::kI64)
    throw FileError(source, "tensor 'choose' must be I32 or I64 (pixel indices)");
  if (squeezed(choose_t.shape, 1) != std::vector<int64_t>{n})
    throw FileError(source, "tensor 'choose' is " + shape_text(choose_t.shape) + ", expected [" +
                                std::to_string(n) + "] (one pixel per point)");
  const std::vector<int64_t> choose64 = choose_t.to_i64();
  std::vector<int32_t> choose(choose64.size());
  const int64_t pixels = static_cast<int64_t>(c.height) * c.width;
  for (size_t i = 0; i < choose64.size(); ++i) {
    if (choose64[i] < 0 || choose64[i] >= pixels)
      throw FileError(source, "tensor 'choose' holds " + std::to_string(choose64[i]) +
                                  " at element " + std::to_string(i) + ", outside the " +
                                  std::to_string(pixels) + " pixels of the image");
    choose[i] = static_cast<int32_t>(choose64[i]);
  }

  const std::set<std::string> used = {"rgb", cloud_t.name, "choose"};
  for (const SafetensorsTensor& t : inputs.tensors) {
    const auto& outs = output_names(run.layout);
    if (!used.count(t.name) && std::find(outs.begin(), outs.end(), t.name) == outs.end())
      run.ignored.push_back(t.name);
  }

  Graph g;
  const TensorId rgb_id = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud_id = g.input("cloud", f32({channels, n}));
  const TensorId choose_id = g.input("choose", i32({n}));
  const NetworkTensors net = build_network(g, c, model.weights, rgb_id, cloud_id, choose_id);
  g.output("seg", net.heads.seg);
  g.output("kp", net.heads.kp);
  g.output("ctr", net.heads.ctr);
  Plan plan(ctx, std::move(g));
  plan.set_input("rgb", rgb);
  plan.set_input("cloud", cloud);
  plan.set_input("choose", choose);
  plan.run();
  const std::vector<float> seg = plan.output("seg"), kp = plan.output("kp"),
                           ctr = plan.output("ctr");
  const int64_t classes = c.num_classes, k = c.num_keypoints;
  if (!official) {
    run.outputs = {{"seg", {classes, n}, seg}, {"kp", {3 * k, n}, kp}, {"ctr", {3, n}, ctr}};
    return run;
  }
  std::vector<float> seg_t(seg.size()), kp_t(kp.size()), ctr_t(ctr.size());
  for (int64_t p = 0; p < n; ++p) {
    for (int64_t cl = 0; cl < classes; ++cl)
      seg_t[p * classes + cl] = seg[cl * n + p];
    for (int64_t j = 0; j < k; ++j)
      for (int64_t d = 0; d < 3; ++d)
        kp_t[(j * n + p) * 3 + d] = kp[(j * 3 + d) * n + p];
    for (int64_t d = 0; d < 3; ++d)
      ctr_t[p * 3 + d] = ctr[d * n + p];
  }
  run.outputs = {{"pred_rgbd_seg", {1, n, classes}, seg_t},
                 {"pred_kp_of", {1, k, n, 3}, kp_t},
                 {"pred_ctr_of", {1, 1, n, 3}, ctr_t}};
  return run;
}

std::vector<OutputComparison> compare_with_references(const NetworkRun& run,
                                                      const SafetensorsFile& inputs) {
  std::vector<OutputComparison> out;
  for (const NamedTensor& o : run.outputs) {
    const SafetensorsTensor* ref = inputs.find(o.name);
    if (!ref) continue;
    OutputComparison c;
    c.name = o.name;
    c.count = o.data.size();
    c.shape_ok =
        ref->dtype == SafetensorsDType::kF32 && squeezed(ref->shape, 1) == squeezed(o.shape, 1);
    if (!c.shape_ok) {
      out.push_back(c);
      continue;
    }
    const std::vector<float> want = ref->to_f32();
    double err2 = 0, ref2 = 0;
    bool nan = false;
    for (size_t i = 0; i < want.size(); ++i) {
      const double g = o.data[i], w = want[i];
      if (std::isnan(g) || std::isnan(w)) {
        nan = true;
        continue;
      }
      const double d = std::fabs(g - w), scale = std::max(std::fabs(g), std::fabs(w));
      c.max_abs = std::max(c.max_abs, d);
      if (scale > 0) c.max_rel = std::max(c.max_rel, d / scale);
      if (!(d <= 1e-3 || d <= 1e-3 * scale)) ++c.mismatches;
      err2 += d * d;
      ref2 += w * w;
    }
    c.nmse = ref2 > 0 ? err2 / ref2 : (err2 > 0 ? INFINITY : 0.0);
    c.pass = !nan && c.mismatches == 0 && c.nmse <= 1e-7 && c.count > 0;
    out.push_back(c);
  }
  return out;
}

}  // namespace pvn3d
