// `pvn3d info MODEL` and `pvn3d make-random-model`.
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/model_file.h"

namespace pvn3d::cli {

namespace {

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", v[0], v[1], v[2]);
  return buf;
}

}  // namespace

const char* const kInfoUsage =
    "  info MODEL\n      print a model file's configuration, classes, keypoints and parameter "
    "count\n";
const char* const kMakeRandomModelUsage =
    "  make-random-model --out M.pvn3d [--config tiny|full|compact (tiny)] [--classes N] [--seed S "
    "(1)]\n"
    "      [--size WxH (the configuration's image size)]\n"
    "      write a model file with random weights and made-up cube objects (tests, pipelines)\n";

int info_command(int argc, char** argv) {
  const Args a("info", argc, argv, {});
  if (a.positional().size() != 1) throw std::runtime_error("info: expected one MODEL file");
  const std::string path = a.positional()[0];
  const Model m = load_model(path);
  const NetworkConfig& c = m.config;
  std::cout << "model        " << path << "\n"
            << "source       " << (m.source.empty() ? "(not recorded)" : m.source) << "\n"
            << "config       " << c.name << ": image " << c.height << " x " << c.width << ", "
            << c.num_points << " points, " << c.num_keypoints << " keypoints, fused width "
            << c.fused_channels() << "\n"
            << "parameters   " << m.parameter_count() << " (" << m.weights.tensors().size()
            << " tensors)\n"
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
  return 0;
}

int make_random_model_command(int argc, char** argv) {
  const Args a("make-random-model", argc, argv,
               {{"--out", true},
                {"--config", true},
                {"--classes", true},
                {"--seed", true},
                {"--size", true}});
  const auto out_path = a.get("--out");
  if (!out_path) throw std::runtime_error("make-random-model: --out is required");
  const std::string out = *out_path;
  const std::string config = a.get("--config", "tiny");
  const int classes = static_cast<int>(a.integer("--classes", 0, 0, 1000));
  const uint32_t seed = static_cast<uint32_t>(a.integer("--seed", 1, 0, UINT32_MAX));
  NetworkConfig c = NetworkConfig::named(config, classes);
  if (const auto size = a.get("--size")) {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream in(*size);
    if (!(in >> w >> x >> h) || x != 'x' || !in.eof())
      throw std::runtime_error("make-random-model: --size must be WIDTHxHEIGHT, e.g. 128x96");
    c.width = w;
    c.height = h;
  }
  c.validate();
  save_model(make_random_model(c, seed), out);
  std::cout << "wrote " << out << " (" << config << ", " << c.num_classes
            << " classes, random weights, seed " << seed << ")\n";
  return 0;
}

}  // namespace pvn3d::cli
