// pvn3d object-info: a custom object's keypoints, corners, centre, radius and diameter, as the
// `objects` entry of the model file needs them (host/object_info.h).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/object_info.h"

namespace pvn3d::cli {

const char* const kObjectInfoUsage =
    "  object-info MESH.ply|.off [--units mm|m (mm)] [--name NAME] [--symmetric]\n"
    "      [--keypoints N (8)] [--out FILE]   keypoints (FPS), bbox corners and centre, radius "
    "and\n"
    "      diameter in metres, as the model file's `objects` entry (JSON)\n";

int object_info_command(int argc, char** argv) {
  const Args a("object-info", argc, argv,
               {{"--units", true},
                {"--name", true},
                {"--symmetric", false},
                {"--keypoints", true},
                {"--out", true}});
  if (a.positional().size() != 1) throw std::runtime_error("object-info: expected one MESH file");
  const std::string path = a.positional()[0];
  const std::string units = a.get("--units", "mm");
  if (units != "mm" && units != "m")
    throw std::runtime_error("object-info: --units must be mm or m");
  const Mesh mesh = read_mesh(path);
  const auto k = static_cast<size_t>(a.integer("--keypoints", 8, 1, 1024));
  const ObjectGeometry g = object_geometry(mesh, units == "mm" ? 0.001 : 1.0, k);
  const std::string name = a.get("--name", std::filesystem::path(path).stem().string());
  const std::string text = object_entry_json(g, name, a.has("--symmetric")).dump(2) + "\n";
  if (const auto out = a.get("--out")) {
    std::ofstream f(*out);
    if (!(f << text)) throw std::runtime_error(*out + ": cannot write");
  } else {
    std::cout << text;
  }
  return 0;
}

}  // namespace pvn3d::cli
