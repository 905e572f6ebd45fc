#include "kernels/track_icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>

#include "kernels/camera.h"
#include "kernels/image_ops.h"
#include "kernels/loop_budget.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/int_math.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 64;
// Camera tensor words (shaders/include/camera.glsl).
constexpr int kFx = 0, kFy = 1, kCx = 2, kCy = 3, kInvFx = 4, kInvFy = 5, kInvDepthScale = 7;

void require_positive(float v, const char* what) {
  if (!(v > 0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(what) + " must be finite and positive, got " +
                                std::to_string(v));
}
}  // namespace

TrackNormalEquationsOp::TrackNormalEquationsOp(TrackAssociation a) : a_(a) {
  if (a.width < 1 || a.height < 1)
    throw std::invalid_argument("track_normal_equations: the image size must be positive, got " +
                                std::to_string(a.width) + " x " + std::to_string(a.height));
  require_positive(a.gate, "track_normal_equations: gate");
  require_positive(a.tukey_c, "track_normal_equations: tukey_c");
  require_positive(a.edge, "track_normal_equations: edge");
  require_positive(a.min_z, "track_normal_equations: min_z");
}

std::vector<TensorDesc> TrackNormalEquationsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 5, "depth, camera, poses, model, counts");
  expect_desc(in[0], i32({packed_depth_words(a_.height, a_.width)}), "depth (u16, packed)");
  expect_desc(in[1], f32({kCameraWords}), "camera");
  expect_dtype(in[2], DType::kF32, "poses");
  if (in[2].shape.rank() != 2 || in[2].shape[1] != kTrackPoseWords || in[2].shape[0] < 1)
    throw std::invalid_argument("poses must be [S >= 1, 16], got " + in[2].str());
  expect_dtype(in[3], DType::kF32, "model");
  if (in[3].shape.rank() != 3 || in[3].shape[2] != kTrackModelWords || in[3].shape[0] < 1 ||
      in[3].shape[1] < 1)
    throw std::invalid_argument("model must be [classes, M, 8], got " + in[3].str());
  if (in[3].shape[1] > kTrackMaxModelPoints)
    throw std::invalid_argument("model has " + std::to_string(in[3].shape[1]) +
                                " points per class, more than " +
                                std::to_string(kTrackMaxModelPoints));
  expect_desc(in[4], i32({in[3].shape[0]}), "counts");
  return {f32({in[2].shape[0], kTrackSumWords})};
}

void TrackNormalEquationsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                    const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t width, height, model_stride, classes;
    float gate, tukey_c, edge, min_z;
    uint32_t model_normals;
    PVN3D_PUSH_FIELDS(Push, width, height, model_stride, classes, gate, tukey_c, edge, min_z,
                      model_normals)
  } push{static_cast<uint32_t>(a_.width),
         static_cast<uint32_t>(a_.height),
         checked_u32(in[3].desc.shape[1], "model points"),
         checked_u32(in[3].desc.shape[0], "model classes"),
         a_.gate,
         a_.tukey_c,
         a_.edge,
         a_.min_z,
         a_.model_normals ? 1u : 0u};
  // The loop over the model points (ceil(M / 64) trips + 1) and the tree reduction (7 runs); the
  // rest is unrolled.
  expect_within_loop_budget(
      rec, ceil_div<uint64_t>(push.model_stride, kLocal) + 1 + 8,
      "track_normal_equations over " + std::to_string(push.model_stride) + " model points");
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::read(in[3]), Binding::read(in[4]), Binding::write(out[0])};
  rec.dispatch(rec.pipeline(shaders::track_normal_equations, SpecConstants().set(0, kLocal)), b,
               push, {checked_u32(in[2].desc.shape[0], "slots"), 1, 1});
}

TrackSolveOp::TrackSolveOp(TrackStep s) : s_(s) {
  if (!(s.min_inliers >= 6))
    throw std::invalid_argument("track_solve: min_inliers must be >= 6 (6 unknowns), got " +
                                std::to_string(s.min_inliers));
  if (!(s.damping >= 0) || !std::isfinite(s.damping))
    throw std::invalid_argument("track_solve: damping must be finite and >= 0");
  require_positive(s.max_rotation, "track_solve: max_rotation");
  require_positive(s.max_translation, "track_solve: max_translation");
}

std::vector<TensorDesc> TrackSolveOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "poses, sums");
  expect_dtype(in[0], DType::kF32, "poses");
  if (in[0].shape.rank() != 2 || in[0].shape[1] != kTrackPoseWords || in[0].shape[0] < 1)
    throw std::invalid_argument("poses must be [S >= 1, 16], got " + in[0].str());
  expect_desc(in[1], f32({in[0].shape[0], kTrackSumWords}), "sums");
  return {in[0]};
}

void TrackSolveOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                          const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t slots;
    float min_inliers, damping, max_rotation, max_translation;
    PVN3D_PUSH_FIELDS(Push, slots, min_inliers, damping, max_rotation, max_translation)
  } push{checked_u32(in[0].desc.shape[0], "slots"), s_.min_inliers, s_.damping, s_.max_rotation,
         s_.max_translation};
  // Every loop of track_solve is unrolled: no loop budget to check.
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  rec.dispatch(rec.pipeline(shaders::track_solve, SpecConstants().set(0, kLocal)), b, push,
               grid_1d(push.slots, kLocal, rec.device().limits));
}

TensorId add_track_normal_equations(Graph& g, const std::string& name, TensorId depth,
                                    TensorId camera, TensorId poses, TensorId model,
                                    TensorId counts, const TrackAssociation& a) {
  return g.add(name, std::make_shared<TrackNormalEquationsOp>(a),
               {depth, camera, poses, model, counts})[0];
}

TensorId add_track_solve(Graph& g, const std::string& name, TensorId poses, TensorId sums,
                         const TrackStep& s) {
  return g.add(name, std::make_shared<TrackSolveOp>(s), {poses, sums})[0];
}

namespace {

struct DepthView {
  std::span<const int32_t> words;
  int width, height;
  float metres_per_unit;
  float at(int x, int y) const {
    const uint32_t i = static_cast<uint32_t>(y) * static_cast<uint32_t>(width) + x;
    const uint32_t w = static_cast<uint32_t>(words[i >> 1]);
    return static_cast<float>((w >> (16 * (i & 1u))) & 0xFFFFu) * metres_per_unit;
  }
};

Eigen::Vector3f backproject(std::span<const float> cam, int x, int y, float z) {
  return {(static_cast<float>(x) - cam[kCx]) * cam[kInvFx] * z,
          (static_cast<float>(y) - cam[kCy]) * cam[kInvFy] * z, z};
}

bool tangent(const DepthView& d, std::span<const float> cam, float edge, int x, int y, int dx,
             int dy, float z, const Eigen::Vector3f& q, Eigen::Vector3f& along) {
  const int xf = x + dx, yf = y + dy;
  if (xf < d.width && yf < d.height) {
    const float zf = d.at(xf, yf);
    if (zf > 0 && std::abs(zf - z) < edge) {
      along = backproject(cam, xf, yf, zf) - q;
      return true;
    }
  }
  const int xb = x - dx, yb = y - dy;
  if (xb >= 0 && yb >= 0) {
    const float zb = d.at(xb, yb);
    if (zb > 0 && std::abs(zb - z) < edge) {
      along = q - backproject(cam, xb, yb, zb);
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<float> track_normal_equations_reference(
    std::span<const int32_t> depth, std::span<const float> camera, std::span<const float> poses,
    std::span<const float> model, std::span<const int32_t> counts, const TrackAssociation& a) {
  const DepthView d{depth, a.width, a.height, camera[kInvDepthScale]};
  const int64_t slots = static_cast<int64_t>(poses.size()) / kTrackPoseWords;
  const int64_t classes = static_cast<int64_t>(counts.size());
  const int64_t stride = static_cast<int64_t>(model.size()) / kTrackModelWords / classes;
  std::vector<float> out(slots * kTrackSumWords, 0.0f);
  for (int64_t slot = 0; slot < slots; ++slot) {
    const float* pose = &poses[slot * kTrackPoseWords];
    const int cls = static_cast<int>(pose[13]);
    if (pose[12] == 0 || cls < 0 || cls >= classes) continue;
    Eigen::Matrix3f r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r(i, j) = pose[3 * i + j];
    const Eigen::Vector3f t(pose[9], pose[10], pose[11]);
    double acc[kTrackSumWords] = {};
    for (int32_t m = 0; m < counts[cls]; ++m) {
      const float* mp = &model[(cls * stride + m) * kTrackModelWords];
      const Eigen::Vector3f point(mp[0], mp[1], mp[2]), normal(mp[4], mp[5], mp[6]);
      const Eigen::Vector3f s = r * point + t;
      const Eigen::Vector3f model_n = r * normal;
      if (mp[7] != 0 && model_n.dot(s) >= 0) continue;
      acc[kTrackFront] += 1;
      if (!(s.z() > a.min_z)) continue;
      const float u = camera[kFx] * (s.x() / s.z()) + camera[kCx];
      const float v = camera[kFy] * (s.y() / s.z()) + camera[kCy];
      if (!(u >= -0.5f && v >= -0.5f && u < static_cast<float>(a.width) - 0.5f &&
            v < static_cast<float>(a.height) - 0.5f))
        continue;
      acc[kTrackInView] += 1;
      const int x = std::min(static_cast<int>(std::floor(u + 0.5f)), a.width - 1);
      const int y = std::min(static_cast<int>(std::floor(v + 0.5f)), a.height - 1);
      const float z = d.at(x, y);
      if (!(z > 0)) continue;
      const Eigen::Vector3f q = backproject(camera, x, y, z);
      Eigen::Vector3f du, dv;
      if (!tangent(d, camera, a.edge, x, y, 1, 0, z, q, du) ||
          !tangent(d, camera, a.edge, x, y, 0, 1, z, q, dv))
        continue;
      Eigen::Vector3f n = du.cross(dv);
      const float len = n.norm();
      if (!(len > 1e-12f)) continue;
      n /= len;
      if (n.dot(q) > 0) n = -n;
      if (a.model_normals && mp[7] != 0) n = model_n;
      acc[kTrackMeasured] += 1;
      if (z > s.z() + a.gate) {
        acc[kTrackSeeThrough] += 1;
        continue;
      }
      if (z < s.z() - a.gate) {
        acc[kTrackOccluded] += 1;
        continue;
      }
      const Eigen::Vector3f diff = s - q;
      if (diff.squaredNorm() > a.gate * a.gate) continue;
      const float res = n.dot(diff);
      if (!(std::abs(res) < a.tukey_c)) continue;
      const double ar = static_cast<double>(res) / a.tukey_c;
      const double w = (1 - ar * ar) * (1 - ar * ar);
      const Eigen::Vector3f rot = (s - t).cross(n);
      const double jac[6] = {rot.x(), rot.y(), rot.z(), n.x(), n.y(), n.z()};
      int k = 0;
      for (int i = 0; i < 6; ++i) {
        for (int j = i; j < 6; ++j)
          acc[k++] += w * jac[i] * jac[j];
        acc[kTrackAtb + i] += w * jac[i] * res;
      }
      acc[kTrackResidual2] += static_cast<double>(res) * res;
      acc[kTrackInliers] += 1;
    }
    for (int k = 0; k < kTrackSumWords; ++k)
      out[slot * kTrackSumWords + k] = static_cast<float>(acc[k]);
  }
  return out;
}

std::vector<float> track_solve_reference(std::span<const float> poses, std::span<const float> sums,
                                         const TrackStep& s) {
  std::vector<float> next(poses.begin(), poses.end());
  const int64_t slots = static_cast<int64_t>(poses.size()) / kTrackPoseWords;
  for (int64_t slot = 0; slot < slots; ++slot) {
    const float* pose = &poses[slot * kTrackPoseWords];
    const float* sum = &sums[slot * kTrackSumWords];
    if (pose[12] == 0 || !(sum[kTrackInliers] >= s.min_inliers)) continue;
    Eigen::Matrix<double, 6, 6> a;
    Eigen::Matrix<double, 6, 1> b;
    int k = 0;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j, ++k)
        a(i, j) = a(j, i) = sum[k];
      b[i] = -sum[kTrackAtb + i];
    }
    a.diagonal() *= 1.0 + s.damping;
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(a);
    if (llt.info() != Eigen::Success) continue;
    const Eigen::Matrix<double, 6, 1> x = llt.solve(b);
    const Eigen::Vector3d omega = x.head<3>(), v = x.tail<3>();
    if (!omega.allFinite() || !v.allFinite()) continue;
    double scale = 1;
    if (omega.norm() > s.max_rotation) scale = std::min(scale, s.max_rotation / omega.norm());
    if (v.norm() > s.max_translation) scale = std::min(scale, s.max_translation / v.norm());
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r(i, j) = pose[3 * i + j];
    const double theta = omega.norm() * scale;
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    if (theta > 1e-12) d = Eigen::AngleAxisd(theta, omega.normalized()).toRotationMatrix();
    const Eigen::Matrix3d rn = d * r;
    const Eigen::Vector3d c0 = rn.col(0).normalized();
    const Eigen::Vector3d c1 = (rn.col(1) - c0.dot(rn.col(1)) * c0).normalized();
    const Eigen::Vector3d c2 = c0.cross(c1);
    float* out = &next[slot * kTrackPoseWords];
    for (int i = 0; i < 3; ++i) {
      out[3 * i + 0] = static_cast<float>(c0[i]);
      out[3 * i + 1] = static_cast<float>(c1[i]);
      out[3 * i + 2] = static_cast<float>(c2[i]);
      out[9 + i] = static_cast<float>(pose[9 + i] + v[i] * scale);
    }
  }
  return next;
}

}  // namespace pvn3d::kernels
