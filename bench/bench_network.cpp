// pvn3d-bench: the whole pose estimator (preprocessing, network, voting, fitting) frame by frame,
// or the network alone on given inputs (for bench/compare_torch.py).
//
//   pvn3d-bench [--model M | --config full|tiny|compact] [--classes N] [--frames K (10)] [--warmup
//   W (2)]
//               [--device D] [--points N] [--size HxW] [--top 15] [--json out.json]
//               [--sweep points|size] [--mean-shift auto|official|densest]
//   pvn3d-bench --network-only --model M --inputs io.safetensors [--frames K] [--warmup W]
//
// With --config the weights are random (speed does not depend on them) and the frame is a
// synthetic scene of `pvn3d synth`'s objects rendered at the model's size. GPU stage times come
// from timestamps around every node, summed by the stage tag the estimator gives each node
// (preprocess, network, voting).
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/bench_util.h"
#include "bench/synthetic_frame.h"
#include "host/cli/args.h"
#include "host/model_file.h"
#include "host/network.h"
#include "host/safetensors.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace {

using namespace pvn3d;
using nlohmann::json;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Setup {
  std::string model_path;  // a file to load; a temporary one for --config
  bool temporary = false;
  std::string label;
  ~Setup() {
    if (temporary) std::filesystem::remove(model_path);
  }
};

// A random model of `config` in a temporary file (PoseEstimator loads from a path).
void write_random_model(Setup& s, NetworkConfig config) {
  config.validate();
  s.model_path = (std::filesystem::temp_directory_path() /
                  ("pvn3d-bench-" + std::to_string(::getpid()) + ".pvn3d"))
                     .string();
  save_model(make_random_model(config, 1), s.model_path);
  s.temporary = true;
  s.label = "random " + config.name + " (" + std::to_string(config.num_classes) + " classes)";
}

std::pair<int, int> parse_size(const std::string& text) {
  int h = 0, w = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> h >> x >> w) || x != 'x' || !in.eof() || h <= 0 || w <= 0)
    throw std::runtime_error("--size must be HEIGHTxWIDTH, e.g. 480x640");
  return {h, w};
}

struct RunStats {
  std::vector<double> total, upload, device, fit, icp, pre, net, vote;
  std::vector<NodeTime> nodes;  // the last frame's
  MemorySummary memory;
  ModelSummary model;
  std::string device_name;
  int objects = 0;
};

RunStats run_frames(const std::string& model_path, EstimatorOptions options, int frames,
                    int warmup) {
  options.profile = true;
  PoseEstimator est(model_path, options);
  const bench::SyntheticFrame frame =
      bench::render_synthetic_frame(est.model().width, est.model().height);
  RunStats s;
  for (int i = 0; i < warmup + frames; ++i) {
    const FrameResult r =
        est.estimate(frame.rgb_view(), frame.depth_view(), frame.k, frame.units_per_metre);
    if (i < warmup) continue;
    const StageTimes& t = r.times;
    s.total.push_back(t.total_ms);
    s.upload.push_back(t.upload_ms);
    s.device.push_back(t.device_ms);
    s.fit.push_back(t.fitting_ms);
    s.icp.push_back(t.icp_ms);
    s.pre.push_back(t.preprocess_ms);
    s.net.push_back(t.network_ms);
    s.vote.push_back(t.voting_ms);
    s.objects = static_cast<int>(r.objects.size());
  }
  s.nodes = est.node_times();
  s.memory = est.memory();
  s.model = est.model();
  s.device_name = est.device_name();
  return s;
}

json stats_json(const RunStats& s) {
  auto stage = [](const std::vector<double>& v) {
    return json{{"median_ms", bench::median(v)}, {"p90_ms", percentile(v, 0.9)}};
  };
  return {{"fps_median", 1000.0 / bench::median(s.total)},
          {"total", stage(s.total)},
          {"upload", stage(s.upload)},
          {"device", stage(s.device)},
          {"preprocessing_gpu", stage(s.pre)},
          {"network_gpu", stage(s.net)},
          {"voting_gpu", stage(s.vote)},
          {"readback_and_fitting", stage(s.fit)},
          {"icp", stage(s.icp)},
          {"memory",
           {{"activations_planned", s.memory.activation_bytes},
            {"activations_naive", s.memory.activation_naive_bytes},
            {"constants", s.memory.constant_bytes},
            {"staging", s.memory.staging_bytes}}},
          {"points", s.model.num_points},
          {"width", s.model.width},
          {"height", s.model.height}};
}

void print_stats(const RunStats& s, int top) {
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("  %-22s %9.2f ms median %9.2f ms p90\n", name, bench::median(v),
                percentile(v, 0.9));
  };
  const double med = bench::median(s.total);
  std::printf("frame    %d x %d, %d points, %d objects found\n", s.model.width, s.model.height,
              s.model.num_points, s.objects);
  std::printf("FPS      %.2f (median %.1f ms per frame, p90 %.1f ms over %zu frames)\n",
              1000.0 / med, med, percentile(s.total, 0.9), s.total.size());
  std::printf("stages\n");
  row("upload", s.upload);
  row("preprocessing (GPU)", s.pre);
  row("network (GPU)", s.net);
  row("voting (GPU)", s.vote);
  row("submit to completion", s.device);
  row("readback + fitting", s.fit);
  row("total", s.total);
  const double mib = 1024.0 * 1024.0;
  const MemorySummary& m = s.memory;
  std::printf(
      "memory   activations %.1f MiB planned (%.1f MiB without reuse), constants %.1f MiB, "
      "staging %.2f MiB: %.1f MiB of device memory\n",
      m.activation_bytes / mib, m.activation_naive_bytes / mib, m.constant_bytes / mib,
      m.staging_bytes / mib, (m.activation_bytes + m.constant_bytes + m.staging_bytes) / mib);
  std::vector<NodeTime> nodes = s.nodes;
  double sum = 0;
  for (const auto& n : nodes)
    sum += n.ms;
  std::sort(nodes.begin(), nodes.end(), [](const auto& a, const auto& b) { return a.ms > b.ms; });
  std::printf("top %d of %zu nodes (last frame, GPU timestamps; %.1f ms in all)\n", top,
              nodes.size(), sum);
  for (int i = 0; i < top && i < static_cast<int>(nodes.size()); ++i) {
    const NodeTime& n = nodes[i];
    char rate[32] = "";
    if (n.flops > 0 && n.ms > 0)
      std::snprintf(rate, sizeof rate, "%8.1f GFLOP/s", n.flops / n.ms / 1e6);
    std::printf("  %8.2f ms %5.1f%%  %-18s %s %s\n", n.ms, 100.0 * n.ms / sum, n.type.c_str(), rate,
                n.name.c_str());
  }
}

// The network alone (no preprocessing or voting) on the inputs of a golden file.
int network_only(const cli::Args& a) {
  const auto model_path = a.get("--model"), inputs = a.get("--inputs");
  if (!model_path || !inputs) throw std::runtime_error("--network-only needs --model and --inputs");
  const int frames = static_cast<int>(a.integer("--frames", 5, 1, 100000));
  const int warmup = static_cast<int>(a.integer("--warmup", 1, 0, 100000));
  const Model model = load_model(*model_path);
  const std::vector<std::byte> bytes = read_file_bytes(*inputs);
  const SafetensorsFile io = parse_safetensors(bytes, *inputs);
  auto tensor = [&](const std::string& name) -> const SafetensorsTensor& {
    const SafetensorsTensor* t = io.find(name);
    if (!t) throw std::runtime_error(*inputs + ": no tensor '" + name + "'");
    return *t;
  };
  const NetworkConfig& c = model.config;
  ContextOptions co = ContextOptions::from_environment();
  if (const auto d = a.get("--device")) co.device = *d;
  Context ctx(co);
  Graph g;
  const TensorId rgb = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud = g.input("cloud", f32({3 + c.pointnet.input_features, c.num_points}));
  const TensorId choose = g.input("choose", i32({c.num_points}));
  const NetworkTensors net =
      build_network(g, c, model.weights, rgb, cloud, choose, network_options_for(ctx));
  g.output("seg", net.heads.seg);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("rgb", tensor("rgb").to_f32());
  plan.set_input("cloud", tensor("cloud").to_f32());
  const std::vector<int64_t> ch = tensor("choose").to_i64();
  plan.set_input("choose", std::vector<int32_t>(ch.begin(), ch.end()));
  std::vector<double> gpu, wall;
  for (int i = 0; i < warmup + frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    plan.run();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (i < warmup) continue;
    double sum = 0;
    for (const auto& n : plan.profile())
      sum += n.ms;
    gpu.push_back(sum);
    wall.push_back(ms);
  }
  const json out = {{"device", ctx.info().name},
                    {"driver", ctx.info().driver_info},
                    {"config", c.name},
                    {"frames", frames},
                    {"network_gpu_median_ms", bench::median(gpu)},
                    {"network_wall_median_ms", bench::median(wall)},
                    {"network_wall_min_ms", *std::min_element(wall.begin(), wall.end())}};
  std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const cli::Args a("pvn3d-bench", argc - 1, argv + 1,
                      {{"--model", true},
                       {"--config", true},
                       {"--classes", true},
                       {"--frames", true},
                       {"--warmup", true},
                       {"--device", true},
                       {"--points", true},
                       {"--size", true},
                       {"--top", true},
                       {"--json", true},
                       {"--sweep", true},
                       {"--mean-shift", true},
                       {"--network-only", false},
                       {"--inputs", true}});
    if (a.has("--network-only")) return network_only(a);
    const int frames = static_cast<int>(a.integer("--frames", 10, 1, 100000));
    const int warmup = static_cast<int>(a.integer("--warmup", 2, 0, 100000));
    const int top = static_cast<int>(a.integer("--top", 15, 1, 1000));
    const int classes = static_cast<int>(a.integer("--classes", 0, 0, 1000));
    if (a.has("--model") == a.has("--config"))
      throw std::runtime_error("give exactly one of --model M and --config full|tiny");
    if (a.has("--model") && (a.has("--size") || a.has("--sweep")))
      throw std::runtime_error("--size and --sweep need --config (a model's image size is fixed)");
    EstimatorOptions options;
    options.device = a.get("--device", "");
    options.num_points = static_cast<int>(a.integer("--points", 0, 0, 1 << 20));
    const std::string ms = a.get("--mean-shift", "auto");
    options.mean_shift = ms == "official"  ? MeanShiftMode::kOfficial
                         : ms == "densest" ? MeanShiftMode::kDensest
                                           : MeanShiftMode::kAuto;

    // The runs: one, or one per sweep value.
    struct Variant {
      std::string label;
      NetworkConfig config;
      int points = 0;
    };
    std::vector<Variant> variants;
    std::unique_ptr<Setup> fixed;
    if (a.has("--model")) {
      fixed = std::make_unique<Setup>();
      fixed->model_path = *a.get("--model");
      fixed->label = fixed->model_path;
    } else {
      NetworkConfig c = NetworkConfig::named(*a.get("--config"), classes);
      if (const auto size = a.get("--size")) std::tie(c.height, c.width) = parse_size(*size);
      const std::string sweep = a.get("--sweep", "");
      if (sweep.empty()) {
        variants.push_back({"", c, options.num_points});
      } else if (sweep == "points") {
        for (int n : {4096, 8192, 12288, 24576})
          variants.push_back({"N=" + std::to_string(n), c, n});
      } else if (sweep == "size") {
        for (auto [h, w] : {std::pair{240, 320}, std::pair{480, 640}}) {
          NetworkConfig v = c;
          v.height = h;
          v.width = w;
          variants.push_back({std::to_string(h) + "x" + std::to_string(w), v, options.num_points});
        }
      } else {
        throw std::runtime_error("--sweep must be points or size");
      }
    }

    json results = json::array();
    std::string device_name;
    const size_t runs = fixed ? 1 : variants.size();
    for (size_t i = 0; i < runs; ++i) {
      Setup temp;
      const Setup* s = fixed.get();
      EstimatorOptions o = options;
      std::string label;
      if (!fixed) {
        write_random_model(temp, variants[i].config);
        s = &temp;
        o.num_points = variants[i].points;
        label = variants[i].label;
      }
      const RunStats st = run_frames(s->model_path, o, frames, warmup);
      device_name = st.device_name;
      if (i == 0) {
        std::printf("device   %s\nmodel    %s, %s, %.1f M parameters\n", st.device_name.c_str(),
                    s->label.c_str(), st.model.config.c_str(), st.model.parameters / 1e6);
      }
      if (!label.empty()) std::printf("\n== %s\n", label.c_str());
      print_stats(st, top);
      json r = stats_json(st);
      r["label"] = label.empty() ? s->label : label;
      results.push_back(r);
    }
    if (const auto path = a.get("--json")) {
      std::ofstream out(*path);
      out << json{{"device", device_name},
                  {"frames", frames},
                  {"warmup", warmup},
                  {"runs", results}}
                 .dump(2)
          << "\n";
      if (!out) throw std::runtime_error(*path + ": cannot write");
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "pvn3d-bench: " << e.what() << "\n";
    return 1;
  }
}
