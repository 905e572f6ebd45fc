#include "host/synth/scene_sampler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "host/synth/distractors.h"

namespace pvn3d::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d rot_z(double rad) {
  return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

const RestPose& pick_rest(const SynthObject& o, Rng& rng) {
  double total = 0;
  for (const auto& r : o.rest_poses)
    total += r.weight;
  double u = rng.uniform() * total;
  for (const auto& r : o.rest_poses) {
    if (u < r.weight) return r;
    u -= r.weight;
  }
  return o.rest_poses.back();
}

// An oriented rectangle on the table: centre, unit axes, half extents along them.
struct Footprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(), u = Eigen::Vector2d::UnitX(),
                  v = Eigen::Vector2d::UnitY(), half = Eigen::Vector2d::Zero();
};

// Separating-axis test: the rectangles, each grown by gap / 2, overlap on all four axes.
bool overlap(const Footprint& a, const Footprint& b, double gap) {
  const Eigen::Vector2d d = b.centre - a.centre;
  for (const Eigen::Vector2d& axis : {a.u, a.v, b.u, b.v}) {
    const double ra = a.half.x() * std::abs(a.u.dot(axis)) + a.half.y() * std::abs(a.v.dot(axis));
    const double rb = b.half.x() * std::abs(b.u.dot(axis)) + b.half.y() * std::abs(b.v.dot(axis));
    if (std::abs(d.dot(axis)) > ra + rb + gap) return false;
  }
  return true;
}

Texture random_table(Rng& rng) {
  Texture t;
  const int kind = rng.uniform_int(0, 2);
  t.pattern = kind == 0 ? Pattern::kWood : kind == 1 ? Pattern::kCheckers : Pattern::kNoise;
  // Muted colours, so the objects stand out as they do on real tables.
  const double h = rng.uniform(), s = rng.uniform(0.1, 0.5), v = rng.uniform(0.45, 0.8);
  t.a = hsv_colour(h, s, v);
  // One draw per statement wherever several feed one call: the order in which a call's
  // arguments are evaluated is unspecified (GCC and Clang differ), and a seed must give the same
  // dataset whichever compiler built the tool. The order is the one the shipped data were made
  // with (GCC's, last argument first).
  const double darker = rng.uniform(0.45, 0.75);
  const double hue_shift = rng.uniform(-0.05, 0.05);
  t.b = hsv_colour(std::fmod(h + hue_shift + 1, 1.0), s, v * darker);
  t.period = static_cast<float>(kind == 1 ? rng.uniform(0.04, 0.12) : rng.uniform(0.02, 0.08));
  const double a = rng.uniform(0, kPi);
  t.axis = Eigen::Vector3f(std::cos(a), std::sin(a), 0);
  t.grain = 0.15f;
  t.seed = static_cast<unsigned>(rng.uniform_int(0, 1 << 30));
  return t;
}

// Rests `o` on the table in a random pose next to an object already placed (or anywhere in
// view), with a footprint that overlaps none of `placed`; nothing after 100 attempts.
std::optional<PlacedObject> place(const SynthObject& o, int index, const PinholeCamera& camera,
                                  const SceneSample& s, const Eigen::Vector3d& eye,
                                  const SceneOptions& options, std::vector<Footprint>& placed,
                                  Rng& rng) {
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  const RestPose& rest = pick_rest(o, rng);
  const double yaw = rng.uniform(0, 2 * kPi);
  Eigen::Matrix3d R0 = rest.R;
  if (rest.spin) R0 = R0 * rot_z(rng.uniform(0, 2 * kPi));
  const Eigen::Matrix3d R = rot_z(yaw) * R0;
  // The footprint: the object's xy bounding rectangle before the yaw, then yawed with it.
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  double min_z = 1e9;
  for (const auto& p : o.mesh.positions) {
    const Eigen::Vector3d q = R0 * p.cast<double>();
    min_z = std::min(min_z, q.z());
    lo = lo.cwiseMin(q.head<2>());
    hi = hi.cwiseMax(q.head<2>());
  }
  const Eigen::Matrix2d Ryaw = rot_z(yaw).topLeftCorner<2, 2>();
  Footprint fp;
  fp.u = Ryaw.col(0);
  fp.v = Ryaw.col(1);
  fp.half = 0.5 * (hi - lo);
  const Eigen::Vector2d offset = Ryaw * (0.5 * (lo + hi));  // rectangle centre - origin
  auto inside_view = [&](const Eigen::Vector2d& c) {
    const Eigen::Vector3d pc = s.R_w2c * Eigen::Vector3d(c.x(), c.y(), -min_z) + s.t_w2c;
    if (pc.z() <= 0.05) return false;
    const double u = camera.fx * pc.x() / pc.z() + camera.cx;
    const double v = camera.fy * pc.y() / pc.z() + camera.cy;
    return u > 0.1 * camera.width && u < 0.9 * camera.width && v > 0.1 * camera.height &&
           v < 0.9 * camera.height;
  };
  // Where: next to an object already placed (a cluster, so that objects hide one another in
  // oblique views), else a random pixel away from the border cast onto the table; footprints
  // never overlap, and the centre stays well inside the image.
  for (int attempt = 0; attempt < 100; ++attempt) {
    Eigen::Vector2d c;
    if (!placed.empty() && attempt < 70) {
      const Footprint& n = placed[rng.uniform_int(0, static_cast<int>(placed.size()) - 1)];
      const double a = rng.uniform(0, 2 * kPi);
      const double d = rng.uniform(0, fp.half.norm() + n.half.norm() + options.cluster_spread);
      c = n.centre + d * Eigen::Vector2d(std::cos(a), std::sin(a)) - offset;
    } else {
      const double pix_v = rng.uniform(0.15, 0.85);  // v first: see random_table
      const double pix_u = rng.uniform(0.15, 0.85);
      const Eigen::Vector3d pix(pix_u * camera.width, pix_v * camera.height, 1);
      const Eigen::Vector3d ray = s.R_w2c.transpose() * (K_inv * pix);
      if (ray.z() >= -1e-6) continue;
      c = (eye + (-eye.z() / ray.z()) * ray).head<2>();
    }
    fp.centre = c + offset;
    bool free = inside_view(c);
    for (size_t j = 0; j < placed.size() && free; ++j)
      free = !overlap(fp, placed[j], options.gap);
    if (!free) continue;
    placed.push_back(fp);
    return PlacedObject{index, R, Eigen::Vector3d(c.x(), c.y(), -min_z)};
  }
  return std::nullopt;
}

}  // namespace

void look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, Eigen::Matrix3d& R_w2c,
             Eigen::Vector3d& t_w2c) {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d x = f.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
  const Eigen::Vector3d y = f.cross(x);                                      // image down
  R_w2c.row(0) = x;
  R_w2c.row(1) = y;
  R_w2c.row(2) = f;
  t_w2c = -R_w2c * eye;
}

SceneSample sample_scene(const std::vector<SynthObject>& objects, const PinholeCamera& camera,
                         const SceneOptions& options, Rng& rng) {
  if (objects.empty()) throw std::invalid_argument("sample_scene: no objects");
  SceneSample s;
  const double look_y = rng.uniform(-0.05, 0.05);  // y first: see random_table
  const double look_x = rng.uniform(-0.05, 0.05);
  s.look_at = Eigen::Vector3d(look_x, look_y, 0);
  const double dist = rng.uniform(options.min_distance, options.max_distance);
  const double el = rng.uniform(options.min_elevation_deg, options.max_elevation_deg) * kPi / 180;
  const double az = rng.uniform(0, 2 * kPi);
  const Eigen::Vector3d eye =
      s.look_at + dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                         std::sin(el));
  look_at(eye, s.look_at, s.R_w2c, s.t_w2c);
  s.table = random_table(rng);
  const double lel = rng.uniform(35, 80) * kPi / 180, laz = rng.uniform(0, 2 * kPi);
  s.light_w =
      Eigen::Vector3d(std::cos(lel) * std::cos(laz), std::cos(lel) * std::sin(laz), std::sin(lel));
  s.ambient = rng.uniform(0.3, 0.5);
  s.diffuse = rng.uniform(0.5, 0.7);

  // Which objects: k distinct ones by a partial Fisher-Yates shuffle.
  const int n = static_cast<int>(objects.size());
  const int hi = std::min(options.max_objects, n), lo = std::min(options.min_objects, hi);
  const int k = hi <= 0 ? 0 : rng.uniform_int(lo, hi);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < k; ++i)
    std::swap(order[i], order[rng.uniform_int(i, n - 1)]);

  std::vector<Footprint> placed;
  for (int i = 0; i < k; ++i) {
    // The copies count is drawn only when copies are asked for, so that one-copy datasets keep
    // the draws (and the bytes) of the datasets made before the option.
    const int copies = options.max_copies > 1 ? rng.uniform_int(1, options.max_copies) : 1;
    for (int c = 0; c < copies; ++c)
      if (auto p = place(objects[order[i]], order[i], camera, s, eye, options, placed, rng))
        s.objects.push_back(*p);
  }
  const int dk = options.max_distractors <= 0
                     ? 0
                     : rng.uniform_int(std::max(0, options.min_distractors),
                                       std::max(options.min_distractors, options.max_distractors));
  for (int i = 0; i < dk; ++i) {
    SynthObject d = make_distractor(rng);
    const int index = static_cast<int>(s.distractor_objects.size());
    if (auto p = place(d, index, camera, s, eye, options, placed, rng)) {
      s.distractor_objects.push_back(std::move(d));
      s.distractors.push_back(*p);
    }
  }
  return s;
}

}  // namespace pvn3d::synth
