// `pvn3d info MODEL` and `pvn3d make-random-model`.
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/output_paths.h"
#include "host/model_file.h"

namespace pvn3d::cli {

namespace {

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", v[0], v[1], v[2]);
  return buf;
}

int info_command(int argc, char** argv) {
  CLI::App app{kInfoCommand.summary, "pvn3d info"};
  configure_app(app, exit_status_footer());
  std::string path;
  app.add_option("MODEL", path, "the model file (.pvn3d)")->required();
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  const Model m = load_model(path);
  const NetworkConfig& c = m.config;
  std::cout << "model        " << path << "\n"
            << "source       " << (m.source.empty() ? "(not recorded)" : m.source) << "\n"
            << "config       " << c.name << ": image " << c.width << " x " << c.height
            << " (width x height), " << c.num_points << " points, " << c.num_keypoints
            << " keypoints, fused width " << c.fused_channels() << "\n"
            << "parameters   " << m.learned_parameter_count() << " learned, plus "
            << m.parameter_count() - m.learned_parameter_count()
            << " BatchNorm running statistics (" << m.parameter_count() << " values in "
            << m.weights.tensors().size() << " tensors)\n"
            << "input        " << (m.input.channel_order == ChannelOrder::kRgb ? "RGB" : "BGR")
            << ", depth hole filling " << (m.input.fill_depth_holes ? "on" : "off")
            << ", normals on "
            << (m.input.normals == NormalsMode::kFullCloud ? "the full cloud"
                                                           : "the sampled points")
            << ", at least " << m.input.min_points << " valid points\n"
            << "voting       bandwidth " << m.voting.bandwidth << " m, centre filter "
            << (m.voting.use_center_filter ? "on" : "off") << ", mask refinement "
            << (m.voting.refine_mask ? "on" : "off") << "\n"
            << "classes      " << c.num_classes << " (with background)\n";
  for (size_t i = 0; i < m.objects.size(); ++i) {
    const ObjectInfo& o = m.objects[i];
    std::cout << "  " << i + 1 << " " << o.name << (o.symmetric ? " (symmetric)" : "")
              << ": radius " << o.radius << " m, diameter " << o.diameter << " m, centre "
              << vec(o.center) << "\n";
    for (size_t k = 0; k < o.keypoints.size(); ++k)
      std::cout << "      keypoint " << k << " " << vec(o.keypoints[k]) << "\n";
  }
  return kExitOk;
}

int make_random_model_command(int argc, char** argv) {
  CLI::App app{kMakeRandomModelCommand.summary, "pvn3d make-random-model"};
  configure_app(app, exit_status_footer());
  std::string out, config = "tiny", size;
  long long classes_option = 0, seed_option = 1;
  app.add_option("--out", out, "the model file to write")->type_name("M.pvn3d")->required();
  app.add_option("--config", config, "tiny, full or compact (tiny)")
      ->type_name("NAME")
      ->check(one_of({"tiny", "full", "compact"}));
  app.add_option("--classes", classes_option,
                 "classes with the background (0: the configuration's)")
      ->type_name("N")
      ->transform(integer_in(0, 1000));
  app.add_option("--seed", seed_option, "seed of the random weights (1)")
      ->type_name("S")
      ->transform(integer_in(0, UINT32_MAX));
  const CLI::Option* size_option =
      app.add_option("--size", size, "the image size (the configuration's)")
          ->type_name("WxH")
          ->check(image_size());
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  check_outputs({{"--out", out}});
  const int classes = static_cast<int>(classes_option);
  const uint32_t seed = static_cast<uint32_t>(seed_option);
  NetworkConfig c = NetworkConfig::named(config, classes);
  if (*size_option) std::tie(c.width, c.height) = parse_image_size(size);
  c.validate();
  save_model(make_random_model(c, seed), out);
  std::cout << "wrote " << out << " (" << config << ", " << c.num_classes
            << " classes, random weights, seed " << seed << ")\n";
  return kExitOk;
}

}  // namespace

const Command kInfoCommand{
    "info", "print a model file's configuration, classes, keypoints and parameter count",
    info_command};
const Command kMakeRandomModelCommand{
    "make-random-model", "write a model file with random weights and made-up cube objects (tests)",
    make_random_model_command};

}  // namespace pvn3d::cli
