#include "host/synth/distractors.h"

#include <Eigen/Geometry>
#include <cmath>

#include "host/synth/shapes.h"

namespace pvn3d::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Coarser than the class objects' 6 mm: distractors are never model points, only pixels.
constexpr float kSpacing = 0.01f;

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, axis).toRotationMatrix();
}

// A surface-of-revolution profile for a ball of radius r resting on z = 0.
std::vector<Eigen::Vector2f> ball_profile(float r) {
  std::vector<Eigen::Vector2f> p;
  for (int k = 0; k <= 12; ++k) {
    const double a = kPi * k / 12;
    p.emplace_back(static_cast<float>(r * std::sin(a)), static_cast<float>(r - r * std::cos(a)));
  }
  p.front().x() = 0, p.back().x() = 0;  // exact poles
  return p;
}

Texture random_texture(Rng& rng) {
  Texture t;
  const int kind = rng.uniform_int(0, 3);
  t.pattern = kind == 0   ? Pattern::kStripes
              : kind == 1 ? Pattern::kCheckers
              : kind == 2 ? Pattern::kNoise
                          : Pattern::kWood;
  const double h = rng.uniform();
  // One draw per statement, in the order GCC evaluated the arguments when the held-out sets were
  // made (last first): argument order is unspecified (see random_table in scene_sampler.cpp).
  const double value_a = rng.uniform(0.3, 1.0);
  const double saturation_a = rng.uniform(0.0, 1.0);
  t.a = hsv_colour(h, saturation_a, value_a);
  const double value_b = rng.uniform(0.1, 0.8);
  const double saturation_b = rng.uniform(0.0, 1.0);
  const double hue_shift = rng.uniform(0.0, 0.5);
  t.b = hsv_colour(std::fmod(h + hue_shift, 1.0), saturation_b, value_b);
  t.period = static_cast<float>(rng.uniform(0.01, 0.06));
  const double a = rng.uniform(0, kPi), b = rng.uniform(0, kPi);
  t.axis = Eigen::Vector3f(std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), std::cos(b));
  t.grain = static_cast<float>(rng.uniform(0.0, 0.3));
  t.seed = static_cast<unsigned>(rng.uniform_int(0, 1 << 30));
  return t;
}

}  // namespace

SynthObject make_distractor(Rng& rng) {
  SynthObject o;
  o.name = "distractor";
  o.source = "procedural";
  auto size = [&](double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); };
  const int shape = rng.uniform_int(0, 4);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY();
  if (shape == 0) {  // box
    o.mesh = make_box({size(0.02, 0.2), size(0.02, 0.2), size(0.02, 0.2)}, kSpacing);
    o.rest_poses = {{I, 1, false}, {rot(X, 90), 1, false}, {rot(Y, 90), 1, false}};
  } else if (shape == 1) {  // cylinder
    const float r = size(0.01, 0.07), h = size(0.02, 0.2);
    o.mesh = make_lathe({{0, 0}, {r, 0}, {r, h}, {0, h}}, 24, kSpacing);
    o.rest_poses = {{I, 1, false}, {rot(X, 90), 1, true}};
  } else if (shape == 2) {  // cone or frustum
    const float r = size(0.02, 0.08), top = size(0.0, 0.6) * r, h = size(0.03, 0.18);
    o.mesh = top < 0.005f ? make_lathe({{0, 0}, {r, 0}, {0, h}}, 24, kSpacing)
                          : make_lathe({{0, 0}, {r, 0}, {top, h}, {0, h}}, 24, kSpacing);
    o.rest_poses = {{I, 1, false}, {rot(X, 180), 0.3, false}};
  } else if (shape == 3) {  // ball
    o.mesh = make_lathe(ball_profile(size(0.015, 0.07)), 24, kSpacing);
    o.rest_poses = {{I, 1, false}};
  } else {  // a flat slab: a book, a board, a plate
    o.mesh = make_box({size(0.08, 0.25), size(0.06, 0.2), size(0.005, 0.03)}, kSpacing);
    o.rest_poses = {{I, 1, false}};
  }
  // Origin at the bounding-box centre, as the class objects (the sampler rests any mesh on z = 0).
  const Eigen::Vector3f c = mesh_bounds(o.mesh).center().cast<float>();
  for (auto& p : o.mesh.positions)
    p -= c;
  o.texture = random_texture(rng);
  return o;
}

}  // namespace pvn3d::synth
