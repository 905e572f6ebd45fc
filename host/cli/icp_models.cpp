#include "host/cli/icp_models.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "host/mesh/mesh.h"

namespace pvn3d::cli {

std::vector<std::vector<std::array<float, 3>>> load_icp_models(const std::string& dir) {
  std::vector<std::vector<std::array<float, 3>>> points(1);  // background
  for (int c = 1;; ++c) {
    char name[32];
    std::snprintf(name, sizeof name, "/obj_%06d.ply", c);
    if (!std::filesystem::exists(dir + name)) break;
    const Mesh mesh = read_mesh(dir + name);
    const size_t step = std::max<size_t>(1, mesh.positions.size() / 2000);
    auto& out = points.emplace_back();
    for (size_t i = 0; i < mesh.positions.size(); i += step) {
      const auto& p = mesh.positions[i];
      out.push_back({p.x() * 1e-3f, p.y() * 1e-3f, p.z() * 1e-3f});
    }
  }
  if (points.size() == 1) throw std::runtime_error(dir + ": no obj_000001.ply (ICP models)");
  return points;
}

}  // namespace pvn3d::cli
