#include "host/mesh/mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/io/files.h"

namespace pvn3d {

void compute_vertex_normals(Mesh& mesh) {
  std::vector<Eigen::Vector3f> n(mesh.positions.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.positions[t[0]];
    // The cross product's length is twice the area: the weighting comes for free.
    const Eigen::Vector3f c = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    for (uint32_t i : t)
      n[i] += c;
  }
  for (auto& v : n) {
    const float len = v.norm();
    if (len > 0) v /= len;
  }
  mesh.normals = std::move(n);
}

Bounds mesh_bounds(const Mesh& mesh) {
  if (mesh.positions.empty()) throw std::invalid_argument("mesh has no vertices");
  Bounds b{mesh.positions[0].cast<double>(), mesh.positions[0].cast<double>()};
  for (const auto& p : mesh.positions) {
    b.min = b.min.cwiseMin(p.cast<double>());
    b.max = b.max.cwiseMax(p.cast<double>());
  }
  return b;
}

double mesh_diameter(const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  if (n == 0) throw std::invalid_argument("mesh has no vertices");
  // |p_i - p_j| <= r_i + r_j with r the distance to the bbox centre: visiting vertices by
  // decreasing r, no later pair can beat the best once r_i + r_j <= best.
  const Eigen::Vector3d c = mesh_bounds(mesh).center();
  std::vector<double> r(n);
  for (size_t i = 0; i < n; ++i)
    r[i] = (mesh.positions[i].cast<double>() - c).norm();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return r[a] > r[b]; });
  double best2 = 0;
  for (size_t a = 0; a < n; ++a) {
    const size_t i = order[a];
    if (2 * r[i] <= std::sqrt(best2)) break;
    const Eigen::Vector3d pi = mesh.positions[i].cast<double>();
    for (size_t b = a + 1; b < n; ++b) {
      const size_t j = order[b];
      const double bound = r[i] + r[j];
      if (bound * bound <= best2) break;
      best2 = std::max(best2, (pi - mesh.positions[j].cast<double>()).squaredNorm());
    }
  }
  return std::sqrt(best2);
}

Mesh read_mesh(const std::string& path) {
  auto ends_with = [&](const std::string& ext) {
    if (path.size() < ext.size()) return false;
    std::string tail = path.substr(path.size() - ext.size());
    std::transform(tail.begin(), tail.end(), tail.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return tail == ext;
  };
  const bool ply = ends_with(".ply");
  if (!ply && !ends_with(".off"))
    throw FileError(path, "unknown mesh format (expected .ply or .off)");
  require_regular_file(path);  // a FIFO would block the reader, a device never end (files.h)
  return ply ? read_ply(path) : read_off(path);
}

}  // namespace pvn3d
