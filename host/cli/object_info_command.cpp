// pvn3d object-info: a custom object's keypoints, corners, centre, radius and diameter, as the
// `objects` entry of the model file needs them (host/object_info.h).
#include <filesystem>
#include <iostream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/output_paths.h"
#include "host/io/files.h"
#include "host/model_file.h"
#include "host/object_info.h"

namespace pvn3d::cli {

namespace {

int object_info_command(int argc, char** argv) {
  CLI::App app{kObjectInfoCommand.summary, "pvn3d object-info"};
  configure_app(app, exit_status_footer());
  std::string path, units = "mm", name, out;
  bool symmetric = false;
  long long keypoints = 8, surface_points = 512;
  app.add_option("MESH", path, "the object's mesh (.ply or .off)")->required();
  app.add_option("--units", units, "the mesh's unit: mm or m (mm)")
      ->type_name("U")
      ->check(one_of({"mm", "m"}));
  const CLI::Option* name_option =
      app.add_option("--name", name, "the object's name (the file's stem)")->type_name("NAME");
  app.add_flag("--symmetric", symmetric, "mark the object symmetric (ADD-S, no keypoint sign)");
  app.add_option("--keypoints", keypoints, "keypoints picked by FPS (8)")
      ->type_name("N")
      ->transform(integer_in(1, 1024));
  app.add_option("--surface-points", surface_points,
                 "points spread over the surface, for checking poses against depth (512; 0: none)")
      ->type_name("N")
      ->transform(integer_in(0, static_cast<long long>(kMaxSurfacePoints)));
  const CLI::Option* out_option =
      app.add_option("--out", out, "write the entry here instead of stdout")->type_name("FILE");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  if (*out_option) check_outputs({{"--out", out}}, {{"MESH", path}});
  require_regular_file(path);
  const Mesh mesh = read_mesh(path);
  const auto k = static_cast<size_t>(keypoints);
  const ObjectGeometry g =
      object_geometry(mesh, units == "mm" ? 0.001 : 1.0, k, static_cast<size_t>(surface_points));
  if (!*name_option) name = std::filesystem::path(path).stem().string();
  const std::string why = name_problem(name);
  if (!why.empty())
    throw UsageError("--name", escaped_name(name) + " " + why +
                                   " (names are printable text without quotes or backslashes)");
  const std::string text = object_entry_json(g, name, symmetric).dump(2) + "\n";
  if (*out_option) {
    write_file_atomically(out, text);
  } else {
    std::cout << text;
  }
  return kExitOk;
}

}  // namespace

const Command kObjectInfoCommand{
    "object-info",
    "a mesh's keypoints, box, centre, radius, diameter: a model file's `objects` entry",
    object_info_command};

}  // namespace pvn3d::cli
