// `pvn3d info MODEL` and `pvn3d make-random-model`.
#include <iostream>
#include <stdexcept>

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

int info(const Args& args) {
  if (args.size() != 1) {
    std::cerr << "usage: pvn3d info MODEL\n";
    return 2;
  }
  const Model m = load_model(args[0]);
  const NetworkConfig& c = m.config;
  std::cout << "model        " << args[0] << "\n"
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

int make_random_model(const Args& args) {
  std::string config = "tiny", out;
  int classes = 0;
  uint32_t seed = 1;
  for (size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value");
      return args[++i];
    };
    if (args[i] == "--config")
      config = value();
    else if (args[i] == "--classes")
      classes = std::stoi(value());
    else if (args[i] == "--seed")
      seed = static_cast<uint32_t>(std::stoul(value()));
    else if (args[i] == "--out")
      out = value();
    else
      throw std::invalid_argument("unknown option " + args[i]);
  }
  if (out.empty() || (config != "tiny" && config != "full")) {
    std::cerr << "usage: pvn3d make-random-model --out M.pvn3d [--config tiny|full] "
                 "[--classes N] [--seed S]\n";
    return 2;
  }
  NetworkConfig c = config == "tiny" ? NetworkConfig::tiny() : NetworkConfig::full();
  if (classes > 0) c.num_classes = classes;
  c.validate();
  save_model(make_random_model(c, seed), out);
  std::cout << "wrote " << out << " (" << config << ", " << c.num_classes
            << " classes, random weights, seed " << seed << ")\n";
  return 0;
}

}  // namespace pvn3d::cli
