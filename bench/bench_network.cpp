// pvn3d-bench: the whole pose estimator (preprocessing, network, voting, fitting) frame by frame,
// or the network alone on given inputs (for bench/compare_torch.py).
//
//   pvn3d-bench [--model M | --config full|tiny|compact] [--classes N] [--frames K (10)] [--warmup
//   W (2)]
//               [--device D] [--points N] [--size HxW] [--top 15] [--json out.json]
//               [--sweep points|size] [--mean-shift auto|official|densest] [--throughput]
//               [--first-pose] [--no-warm-up]
//   pvn3d-bench --network-only --model M --inputs io.safetensors [--frames K] [--warmup W]
//   pvn3d-bench --help: the options
//
// With --config the weights are random (speed does not depend on them) and the frame is a
// synthetic scene of `pvn3d synth`'s objects rendered at the model's size. GPU stage times come
// from timestamps around every node, summed by the stage tag the estimator gives each node
// (preprocess, network, voting). --first-pose: construction and first frame with every cache
// cold and warm (bench/first_pose.h).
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
#include "bench/first_pose.h"
#include "bench/synthetic_frame.h"
#include "bench/throughput.h"
#include "host/cli/cli_options.h"
#include "host/cli/precision_option.h"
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

struct RunStats {
  std::vector<double> total, upload, device, fit, icp, pre, net, vote;
  std::vector<NodeTime> nodes;  // the last frame's
  MemorySummary memory;
  ModelSummary model;
  std::string device_name;
  Precision precision = Precision::kFp32;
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
  s.precision = est.precision();
  return s;
}

json stats_json(const RunStats& s) {
  auto stage = [](const std::vector<double>& v) {
    return json{{"median_ms", bench::median(v)}, {"p90_ms", percentile(v, 0.9)}};
  };
  return {{"fps_median", 1000.0 / bench::median(s.total)},
          {"precision", s.precision == Precision::kFp16 ? "fp16" : "fp32"},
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

struct BenchArgs {
  std::string model, config, device, size, json, sweep, mean_shift = "auto", inputs,
                                                        precision = "auto";
  int classes = 0, frames = 10, warmup = 2, points = 0, top = 15;
  bool network_only = false, throughput = false, first_pose = false, first_pose_child = false,
       no_warm_up = false;
};

// The network alone (no preprocessing or voting) on the inputs of a golden file.
int network_only(const BenchArgs& a, bool frames_given, bool warmup_given) {
  if (a.model.empty() || a.inputs.empty())
    throw cli::UsageError("--network-only", "needs --model and --inputs");
  const int frames = frames_given ? a.frames : 5;
  const int warmup = warmup_given ? a.warmup : 1;
  const Model model = load_model(a.model);
  const std::vector<std::byte> bytes = read_file_bytes(a.inputs);
  const SafetensorsFile io = parse_safetensors(bytes, a.inputs);
  auto tensor = [&](const std::string& name) -> const SafetensorsTensor& {
    const SafetensorsTensor* t = io.find(name);
    if (!t) throw std::runtime_error(a.inputs + ": no tensor '" + name + "'");
    return *t;
  };
  const NetworkConfig& c = model.config;
  ContextOptions co = ContextOptions::from_environment();
  if (!a.device.empty()) co.device = a.device;
  Context ctx(co);
  Graph g;
  const TensorId rgb = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud = g.input("cloud", f32({3 + c.pointnet.input_features, c.num_points}));
  const TensorId choose = g.input("choose", i32({c.num_points}));
  const NetworkOptions net_options =
      network_options_for(ctx, kernels::parse_precision(a.precision));
  const NetworkTensors net = build_network(g, c, model.weights, rgb, cloud, choose, net_options);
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
                    {"precision", net_options.features == DType::kF16 ? "fp16" : "fp32"},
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
  CLI::App app{
      "the whole pose estimator frame by frame (--config: random weights on a synthetic scene), "
      "or the network alone on given inputs (--network-only)",
      "pvn3d-bench"};
  cli::configure_app(app, "exit status: 0 done; 1 an error; 2 a bad option");
  BenchArgs a;
  CLI::Option* model = app.add_option("--model", a.model, "a model file")->type_name("M");
  CLI::Option* config =
      app.add_option("--config", a.config, "full, tiny or compact: random weights")
          ->type_name("NAME")
          ->check(cli::one_of({"full", "tiny", "compact"}));
  app.add_option("--classes", a.classes, "classes with --config (the configuration's)")
      ->transform(cli::integer_in(0, 1000));
  const CLI::Option* frames =
      app.add_option("--frames", a.frames, "timed frames (10; --network-only 5)")
          ->transform(cli::integer_in(1, 100000));
  const CLI::Option* warmup =
      app.add_option("--warmup", a.warmup, "untimed frames first (2; --network-only 1)")
          ->transform(cli::integer_in(0, 100000));
  app.add_option("--device", a.device, "device index or name substring (default: PVN3D_DEVICE)");
  app.add_option("--points", a.points, "points sampled per frame (0: the model's)")
      ->transform(cli::integer_in(0, 1 << 20));
  const CLI::Option* size = app.add_option("--size", a.size, "image size with --config")
                                ->type_name("HxW")
                                ->check(cli::image_size());
  app.add_option("--top", a.top, "nodes listed, slowest first (15)")
      ->transform(cli::integer_in(1, 1000));
  const CLI::Option* json_option =
      app.add_option("--json", a.json, "write the report as JSON")->type_name("FILE");
  const CLI::Option* sweep =
      app.add_option("--sweep", a.sweep, "points (N = 4096 .. 24576) or size (240x320, 480x640)")
          ->check(cli::one_of({"points", "size"}));
  app.add_option("--mean-shift", a.mean_shift, "auto, official or densest (auto)")
      ->check(cli::one_of({"auto", "official", "densest"}));
  app.add_flag("--network-only", a.network_only, "time the network alone on --inputs");
  cli::add_precision_option(app, a.precision);
  app.add_flag("--throughput", a.throughput,
               "frames per second with 1 and 2 frames in flight, 1 and 2 estimators on one device "
               "(bench/throughput.h)");
  app.add_flag(
      "--first-pose", a.first_pose,
      "time to first pose (construction + first frame), every cache cold and warm, "
      "with and without the warm-up frame (bench/first_pose.h); --frames later frames (3)");
  app.add_flag("--no-warm-up", a.no_warm_up,
               "construct without the warm-up frame (EstimatorOptions::warm_up = false)");
  // One start of --first-pose, in the child process it runs (not for people).
  app.add_flag("--first-pose-child", a.first_pose_child)->group("");
  app.add_option("--inputs", a.inputs, "safetensors with rgb, cloud, choose (a golden file)")
      ->type_name("io.safetensors");
  if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
  return cli::run_tool("pvn3d-bench", [&]() -> int {
    if (a.network_only) return network_only(a, frames->count() > 0, warmup->count() > 0);
    const int first_pose_frames = frames->count() > 0 ? a.frames : 3;
    if (bool(*model) == bool(*config))
      throw cli::UsageError("--model, --config", "give exactly one of --model M and --config NAME");
    if (*model && (*size || *sweep))
      throw cli::UsageError("--size, --sweep", "need --config (a model's image size is fixed)");
    const int top = a.top;
    EstimatorOptions options;
    options.device = a.device;
    options.num_points = a.points;
    options.warm_up = !a.no_warm_up;
    options.precision = cli::parse_precision_option(a.precision);
    if (a.first_pose_child) {
      if (!*model) throw cli::UsageError("--first-pose-child", "needs --model");
      return bench::first_pose_child(a.model, options, first_pose_frames);
    }
    const std::string& ms = a.mean_shift;
    options.mean_shift = ms == "official"  ? MeanShiftMode::kOfficial
                         : ms == "densest" ? MeanShiftMode::kDensest
                                           : MeanShiftMode::kAuto;
    const int frame_count = a.frames, warmup_count = a.warmup;

    // The runs: one, or one per sweep value.
    struct Variant {
      std::string label;
      NetworkConfig config;
      int points = 0;
    };
    std::vector<Variant> variants;
    std::unique_ptr<Setup> fixed;
    if (*model) {
      fixed = std::make_unique<Setup>();
      fixed->model_path = a.model;
      fixed->label = fixed->model_path;
    } else {
      NetworkConfig c = NetworkConfig::named(a.config, a.classes);
      if (*size) std::tie(c.height, c.width) = cli::parse_image_size(a.size);
      const std::string& sweep = a.sweep;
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
      if (a.first_pose) {
        std::printf("model    %s\n", s->label.c_str());
        const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
        json fp = bench::run_first_pose(self, s->model_path, o, first_pose_frames);
        device_name = fp["device"];
        results.push_back({{"label", label.empty() ? s->label : label}, {"first_pose", fp}});
        continue;
      }
      if (a.throughput) {
        std::printf("model    %s\n", s->label.c_str());
        json r = {
            {"label", label.empty() ? s->label : label},
            {"throughput", bench::run_throughput(s->model_path, o, frame_count, warmup_count)}};
        results.push_back(r);
        continue;
      }
      const RunStats st = run_frames(s->model_path, o, frame_count, warmup_count);
      device_name = st.device_name;
      if (i == 0) {
        std::printf("device   %s\nmodel    %s, %s, %.1f M parameters, %s features\n",
                    st.device_name.c_str(), s->label.c_str(), st.model.config.c_str(),
                    st.model.parameters / 1e6, st.precision == Precision::kFp16 ? "fp16" : "fp32");
      }
      if (!label.empty()) std::printf("\n== %s\n", label.c_str());
      print_stats(st, top);
      json r = stats_json(st);
      r["label"] = label.empty() ? s->label : label;
      results.push_back(r);
    }
    if (*json_option) {
      std::ofstream out(a.json);
      out << json{{"device", device_name},
                  {"frames", frame_count},
                  {"warmup", warmup_count},
                  {"runs", results}}
                 .dump(2)
          << "\n";
      if (!out) throw std::runtime_error(a.json + ": cannot write");
    }
    return 0;
  });
}
