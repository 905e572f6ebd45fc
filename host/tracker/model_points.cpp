#include "host/tracker/model_points.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "host/io/file_error.h"
#include "host/io/files.h"
#include "host/mesh/mesh.h"

namespace pvn3d::tracker {

void load_model_points(const std::string& dir, int classes, TrackerOptions& options,
                       bool with_normals, size_t max_points) {
  require_directory(dir, "a folder of object meshes (obj_000001.ply, ...)");
  options.model_points.assign(static_cast<size_t>(classes), {});
  options.model_normals.assign(static_cast<size_t>(classes), {});
  int found = 0;
  for (int c = 1; c < classes; ++c) {
    char name[32];
    std::snprintf(name, sizeof name, "/obj_%06d.ply", c);
    const std::string path = dir + name;
    if (!std::filesystem::exists(path)) continue;
    require_regular_file(path);
    Mesh mesh = read_mesh(path);
    if (mesh.positions.empty()) throw FileError(path, "the mesh has no vertices");
    if (mesh.normals.empty()) compute_vertex_normals(mesh);
    bool unit = true;
    for (auto& n : mesh.normals) {
      const float len = n.norm();
      if (!(len > 1e-6f)) unit = false;
      if (len > 1e-6f) n /= len;
    }
    const size_t step = std::max<size_t>(1, (mesh.positions.size() + max_points - 1) / max_points);
    for (size_t i = 0; i < mesh.positions.size(); i += step) {
      const auto& p = mesh.positions[i];
      options.model_points[c].push_back({p.x() * 1e-3f, p.y() * 1e-3f, p.z() * 1e-3f});
      if (unit && with_normals) {
        const auto& n = mesh.normals[i];
        options.model_normals[c].push_back({n.x(), n.y(), n.z()});
      }
    }
    ++found;
  }
  if (found == 0)
    throw FileError(dir, "none of obj_000001.ply .. obj_" + std::to_string(classes - 1) +
                             ".ply (the model's classes) is in this folder");
}

}  // namespace pvn3d::tracker
