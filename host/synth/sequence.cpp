#include "host/synth/sequence.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "host/synth/shapes.h"

namespace pvn3d::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

double object_radius(const SynthObject& o) {
  double r = 0;
  for (const auto& p : o.mesh.positions)
    r = std::max(r, static_cast<double>(p.norm()));
  return r;
}

// The occluder's sideways offset in units of its travel: -1 (out of view on the left) sliding to
// 0 (in front) over the ramp, held for the full occlusion, then sliding on to +1.
double occluder_offset(const SequenceOptions& o, int frame) {
  const int f = frame - o.occlusion_start;
  const int ramp = std::max(1, o.occlusion_ramp);
  if (f < 0) return -1;
  if (f < ramp) return -1 + static_cast<double>(f) / ramp;
  if (f < ramp + o.occlusion_frames) return 0;
  const int g = f - ramp - o.occlusion_frames;
  if (g < ramp) return static_cast<double>(g + 1) / ramp;
  return 1;
}

}  // namespace

bool sequence_fully_occluded(const SequenceOptions& o, int frame) {
  const int f = frame - o.occlusion_start - std::max(1, o.occlusion_ramp);
  return o.occlusion_frames > 0 && f >= 0 && f < o.occlusion_frames;
}

SceneSample sequence_frame(const SceneSample& base, const std::vector<SynthObject>& objects,
                           const SequenceOptions& o, int frame) {
  SceneSample s = base;
  // The camera: base's eye in spherical coordinates about the look-at point, moved smoothly.
  const Eigen::Vector3d eye0 = -base.R_w2c.transpose() * base.t_w2c;
  const Eigen::Vector3d rel = eye0 - base.look_at;
  const double dist0 = rel.norm();
  const double el0 = std::asin(std::clamp(rel.z() / dist0, -1.0, 1.0));
  const double az0 = std::atan2(rel.y(), rel.x());
  const double phase = 2 * kPi * frame / std::max(1, o.swing_period);
  const double az = az0 + o.orbit_deg_per_frame * kPi / 180 * frame;
  const double el = std::clamp(el0 + o.elevation_swing_deg * kPi / 180 * std::sin(phase),
                               10 * kPi / 180, 85 * kPi / 180);
  const double dist = std::max(0.2, dist0 + o.distance_swing * std::sin(0.5 * phase));
  const Eigen::Vector3d eye =
      base.look_at + dist * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                            std::cos(el) * std::sin(az), std::sin(el));
  look_at(eye, base.look_at, s.R_w2c, s.t_w2c);
  if (s.objects.empty()) return s;

  PlacedObject& target = s.objects[0];
  if (o.moving_object) {
    // Back and forth across the first frame's line of sight, turning about the table's normal.
    const Eigen::Vector3d across(-std::sin(az0), std::cos(az0), 0);
    target.t_m2w += o.object_travel * std::sin(phase) * across;
    target.R_m2w =
        Eigen::AngleAxisd(o.object_turn_deg * kPi / 180 * std::sin(phase), Eigen::Vector3d::UnitZ())
            .toRotationMatrix() *
        target.R_m2w;
  }
  const double offset = occluder_offset(o, frame);
  if (o.occlusion_frames > 0 && offset > -1 && offset < 1) {
    // A board halfway between the camera and the object, facing the camera, wide enough to hide
    // the object's bounding sphere with a margin; it slides along the image's x axis.
    const Eigen::Vector3d centre = target.t_m2w;
    const Eigen::Vector3d eye_now = -s.R_w2c.transpose() * s.t_w2c;
    const double r = object_radius(objects[target.object]);
    const double side = 2.0 * r * 0.5 * 1.6 + 0.02;  // the sphere at half the distance, 60 % margin
    const Eigen::Vector3d right = s.R_w2c.row(0).transpose();
    SceneOccluder occ;
    occ.mesh = make_plane(static_cast<float>(side), static_cast<float>(side), 0.02f);
    occ.texture = base.table;
    occ.texture.a = Eigen::Vector3f(0.75f, 0.55f, 0.45f);  // skin-like, unlike any table
    occ.texture.b = Eigen::Vector3f(0.65f, 0.45f, 0.38f);
    // The plane's +z faces the camera: its axes are the camera's x, -y and -z.
    Eigen::Matrix3d r_m2w;
    r_m2w.col(0) = right;
    r_m2w.col(1) = -s.R_w2c.row(1).transpose();
    r_m2w.col(2) = -s.R_w2c.row(2).transpose();
    occ.R_m2w = r_m2w;
    const double travel = 2.5 * side;
    occ.t_m2w = 0.5 * (eye_now + centre) + offset * travel * right;
    s.occluders.push_back(std::move(occ));
  }
  return s;
}

}  // namespace pvn3d::synth
