#include "host/object_info.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace pvn3d {

std::vector<size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points, size_t k,
                                            size_t start) {
  if (k == 0) return {};
  if (start >= points.size()) throw std::invalid_argument("farthest_point_sampling: bad start");
  std::vector<size_t> picked = {start};
  std::vector<double> d2(points.size(), std::numeric_limits<double>::infinity());
  while (picked.size() < k) {
    const Eigen::Vector3d& last = points[picked.back()];
    size_t best = 0;
    double best_d = -1;
    for (size_t i = 0; i < points.size(); ++i) {
      d2[i] = std::min(d2[i], (points[i] - last).squaredNorm());
      if (d2[i] > best_d) {  // strict: the lowest index wins ties
        best_d = d2[i];
        best = i;
      }
    }
    picked.push_back(best);
  }
  return picked;
}

namespace {

// splitmix64: a tiny generator with exactly specified output, so the samples are the same with
// every standard library.
struct SplitMix {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace

SurfaceSamples surface_samples(const Mesh& mesh, double metres_per_unit, size_t count) {
  if (count < 1 || count > kMaxSurfacePoints)
    throw std::invalid_argument("surface samples: count " + std::to_string(count) +
                                " is not in 1.." + std::to_string(kMaxSurfacePoints));
  if (!(metres_per_unit > 0)) throw std::invalid_argument("metres_per_unit must be > 0");
  const size_t nv = mesh.positions.size();
  std::vector<double> cumulative;  // running area over the triangles
  cumulative.reserve(mesh.triangles.size());
  double area = 0;
  for (const auto& t : mesh.triangles) {
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv)
      throw std::invalid_argument("surface samples: a triangle indexes a missing vertex");
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(),
                          b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
    cumulative.push_back(area);
  }
  if (!(area > 0) || !std::isfinite(area))
    throw std::invalid_argument("surface samples: the mesh has no area");
  const bool has_normals = mesh.normals.size() == nv;
  SplitMix rng{0x5eed5eedull};
  const size_t candidates = 16 * count;
  std::vector<Eigen::Vector3d> pts, nrm;
  pts.reserve(candidates);
  nrm.reserve(candidates);
  for (size_t i = 0; i < candidates; ++i) {
    const double u = rng.uniform() * area;
    const size_t f = std::min<size_t>(
        static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                            cumulative.begin()),
        cumulative.size() - 1);
    const auto& t = mesh.triangles[f];
    double r1 = rng.uniform(), r2 = rng.uniform();
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;  // uniform over the triangle
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(),
                          b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;  // a degenerate triangle has no area to be drawn by
    n.normalize();
    if (has_normals) {
      const Eigen::Vector3d vn =
          ((1 - r1 - r2) * mesh.normals[t[0]].cast<double>() +
           r1 * mesh.normals[t[1]].cast<double>() + r2 * mesh.normals[t[2]].cast<double>());
      if (vn.dot(n) < 0) n = -n;
    }
    pts.push_back((a + r1 * (b - a) + r2 * (c - a)) * metres_per_unit);
    nrm.push_back(n);
  }
  SurfaceSamples s;
  s.area = area * metres_per_unit * metres_per_unit;
  for (size_t i : farthest_point_sampling(pts, std::min(count, pts.size()), 0)) {
    s.points.push_back(pts[i]);
    s.normals.push_back(nrm[i]);
  }
  return s;
}

ObjectGeometry object_geometry(const Mesh& mesh, double metres_per_unit, size_t num_keypoints,
                               size_t surface_points) {
  if (mesh.positions.size() < num_keypoints) {
    throw std::invalid_argument("mesh has " + std::to_string(mesh.positions.size()) +
                                " vertices, fewer than the " + std::to_string(num_keypoints) +
                                " keypoints");
  }
  if (!(metres_per_unit > 0)) throw std::invalid_argument("metres_per_unit must be > 0");
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions)
    pts.push_back(p.cast<double>() * metres_per_unit);
  ObjectGeometry g;
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  g.center = 0.5 * (lo + hi);
  g.radius = 0.5 * (hi - lo).norm();
  for (int i = 0; i < 8; ++i) {
    g.corners[i] = {(i & 4) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                    (i & 1) ? hi.z() : lo.z()};
  }
  size_t start = 0;
  double far = -1;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d = (pts[i] - g.center).squaredNorm();
    if (d > far) {
      far = d;
      start = i;
    }
  }
  for (size_t i : farthest_point_sampling(pts, num_keypoints, start))
    g.keypoints.push_back(pts[i]);
  g.diameter = mesh_diameter(mesh) * metres_per_unit;
  if (surface_points > 0) g.surface = surface_samples(mesh, metres_per_unit, surface_points);
  return g;
}

nlohmann::json object_entry_json(const ObjectGeometry& g, const std::string& name, bool symmetric) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json kps = nlohmann::json::array(), corners = nlohmann::json::array();
  for (const auto& k : g.keypoints)
    kps.push_back(vec(k));
  for (const auto& c : g.corners)
    corners.push_back(vec(c));
  nlohmann::json entry = {{"name", name},          {"keypoints", kps},
                          {"corners", corners},    {"center", vec(g.center)},
                          {"radius", g.radius},    {"diameter", g.diameter},
                          {"symmetric", symmetric}};
  if (!g.surface.points.empty()) {
    nlohmann::json pts = nlohmann::json::array(), nrm = nlohmann::json::array();
    for (size_t i = 0; i < g.surface.points.size(); ++i) {
      pts.push_back(vec(g.surface.points[i]));
      nrm.push_back(vec(g.surface.normals[i]));
    }
    entry["surface"] = {{"area", g.surface.area}, {"points", pts}, {"normals", nrm}};
  }
  return entry;
}

}  // namespace pvn3d
