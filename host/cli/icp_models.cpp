#include "host/cli/icp_models.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "host/io/file_error.h"
#include "host/io/files.h"
#include "host/mesh/mesh.h"

namespace pvn3d::cli {

std::vector<std::vector<std::array<float, 3>>> load_icp_models(const std::string& dir,
                                                               const std::string& option) {
  require_directory(dir, "a folder of ICP models (" + option + ")");
  std::vector<std::vector<std::array<float, 3>>> points(1);  // background
  for (int c = 1;; ++c) {
    char name[32];
    std::snprintf(name, sizeof name, "/obj_%06d.ply", c);
    if (!std::filesystem::exists(dir + name)) break;
    require_regular_file(dir + name);
    const Mesh mesh = read_mesh(dir + name);
    const size_t step = std::max<size_t>(1, mesh.positions.size() / 2000);
    auto& out = points.emplace_back();
    for (size_t i = 0; i < mesh.positions.size(); i += step) {
      const auto& p = mesh.positions[i];
      out.push_back({p.x() * 1e-3f, p.y() * 1e-3f, p.z() * 1e-3f});
    }
  }
  if (points.size() == 1)
    throw FileError(dir, "no obj_000001.ply in this folder (" + option +
                             " wants BOP models obj_000001.ply, obj_000002.ply, ... in mm, one "
                             "per class)");
  return points;
}

}  // namespace pvn3d::cli
