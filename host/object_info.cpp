#include "host/object_info.h"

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

ObjectGeometry object_geometry(const Mesh& mesh, double metres_per_unit, size_t num_keypoints) {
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
  return g;
}

nlohmann::json object_entry_json(const ObjectGeometry& g, const std::string& name, bool symmetric) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json kps = nlohmann::json::array(), corners = nlohmann::json::array();
  for (const auto& k : g.keypoints)
    kps.push_back(vec(k));
  for (const auto& c : g.corners)
    corners.push_back(vec(c));
  return {{"name", name},          {"keypoints", kps},
          {"corners", corners},    {"center", vec(g.center)},
          {"radius", g.radius},    {"diameter", g.diameter},
          {"symmetric", symmetric}};
}

}  // namespace pvn3d
