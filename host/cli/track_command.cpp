// pvn3d track: the tracker over each scene's frames in order (host/eval/tracking_predictor.h),
// evaluated as `pvn3d eval` evaluates (the same tables, results JSON and BOP CSV), plus what
// tracking adds: the per-frame time, the detections it needed and the tracking losses.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/eval_outputs.h"
#include "host/cli/output_paths.h"
#include "host/cli/progress.h"
#include "host/eval/bop_names.h"
#include "host/eval/evaluator.h"
#include "host/eval/results_writer.h"
#include "host/eval/tracking_predictor.h"
#include "host/io/file_error.h"
#include "host/io/json_fields.h"
#include "runtime/context.h"
#include "runtime/device_info.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

namespace {

struct TrackArgs {
  std::string dataset, model, split = "test", models, out = "track_results.json", csv,
                              symmetric = "models_info", device;
  long long redetect_every = 0, max_frames = 0, iterations = 6;
  double min_confidence = 0.15, gate = 0.015, initial_gate = 0.04;
  bool model_normals = false, culling = false;
  bool multi_instance = false, keep_better = false;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

nlohmann::json tracking_json(const TrackingStats& s, const TrackArgs& a) {
  return {{"frames", s.frames},
          {"detections", s.detections},
          {"losses", s.losses},
          {"redetect_every", a.redetect_every},
          {"seed_mode", a.keep_better ? "keep better" : "replace"},
          {"track_ms_mean", mean(s.track_ms)},
          {"track_ms_median", percentile(s.track_ms, 0.5)},
          {"track_ms_p95", percentile(s.track_ms, 0.95)},
          {"detection_ms_mean", mean(s.detection_ms)}};
}

int track_command(int argc, char** argv) {
  CLI::App app{kTrackCommand.summary, "pvn3d track"};
  configure_app(app,
                "Each scene starts with a detection by the model; the tracker follows the objects "
                "frame by frame and asks for a new detection after a loss, with nothing tracked, "
                "or every --redetect-every frames.\nTables: as pvn3d eval, then the tracking "
                "figures.\n" +
                    exit_status_footer());
  TrackArgs a;
  app.add_option("--model", a.model, "the model that detects")->type_name("M")->required();
  app.add_option("--dataset", a.dataset, "the BOP dataset folder (video scenes)")
      ->type_name("DIR")
      ->required();
  app.add_option("--redetect-every", a.redetect_every,
                 "detect every K frames as well as when needed (0: only when needed)")
      ->type_name("K")
      ->transform(integer_in(0, 1'000'000));
  app.add_option("--split", a.split, "the split to read (test)")->type_name("NAME");
  app.add_option("--models", a.models,
                 "the models folder for errors and tracking (models_eval if present, else models)")
      ->type_name("FOLDER");
  app.add_option("--out", a.out, "the results JSON (track_results.json)")->type_name("FILE");
  CLI::Option* csv = app.add_option("--csv", a.csv, "the BOP results CSV (default: beside --out)")
                         ->type_name("FILE");
  app.add_option("--symmetric", a.symmetric, "as pvn3d eval (models_info)")->type_name("SPEC");
  app.add_option("--max-frames", a.max_frames, "at most N frames (0: all)")
      ->type_name("N")
      ->transform(integer_in(0, 1LL << 40));
  app.add_option("--iterations", a.iterations, "ICP iterations per frame (6)")
      ->type_name("N")
      ->transform(integer_in(1, 50));
  app.add_option("--min-confidence", a.min_confidence,
                 "below this an object is lost (0.15; about half of a fully visible object's "
                 "points face away, and count, unless --back-face-culling)")
      ->type_name("F")
      ->check(number_in(0, 1));
  app.add_option("--gate", a.gate, "metres: the last ICP iterations' and the confidence's (0.015)")
      ->type_name("M")
      ->check(number_in(0.001, 1));
  app.add_option("--initial-gate", a.initial_gate, "metres: the first ICP iteration's (0.04)")
      ->type_name("M")
      ->check(number_in(0.001, 1));
  app.add_flag("--back-face-culling", a.culling,
               "skip the model points facing away (the meshes' normals): tighter poses, more "
               "losses (bench/RESULTS.md)");
  app.add_flag("--model-normals", a.model_normals,
               "with --back-face-culling: fit along the model's normals, not the depth image's");
  app.add_flag("--multi-instance", a.multi_instance, "detect every centre cluster an instance");
  app.add_flag("--keep-better", a.keep_better,
               "a detection does not replace the tracked poses: each detected pose challenges its "
               "tracked one and the one the depth supports better is kept");
  app.add_option("--device", a.device, "device index or name substring (default: PVN3D_DEVICE)")
      ->type_name("D");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  if (!a.device.empty()) select_device(list_devices(), a.device, "--device");

  ReportInfo info;
  info.dataset = dataset_name(a.dataset);
  info.split = a.split;
  info.csv_path =
      *csv
          ? a.csv
          : (fs::path(a.out).parent_path() / bop::results_csv_name(info.dataset, a.split)).string();
  check_outputs({{"--out", a.out}, {*csv ? "--csv" : "--csv (default)", info.csv_path}});

  const bop::Dataset dataset = bop::Dataset::open(a.dataset, a.split, a.models);
  if (dataset.models_dir().empty()) throw FileError(a.dataset, "no models folder (the tracker's)");
  EvalOptions o;
  o.max_frames = static_cast<size_t>(a.max_frames);
  o.symmetric_obj_ids = symmetric_ids(a.symmetric, dataset);

  TrackingPredictorOptions p;
  p.model_path = a.model;
  p.multi_instance = a.multi_instance;
  p.keep_better = a.keep_better;
  p.device = open_device(a.device);
  p.tracker.redetect_every = static_cast<int>(a.redetect_every);
  p.tracker.iterations = static_cast<int>(a.iterations);
  p.tracker.min_confidence = static_cast<float>(a.min_confidence);
  p.tracker.gate = static_cast<float>(a.gate);
  p.tracker.initial_gate = static_cast<float>(std::max(a.gate, a.initial_gate));
  p.tracker.fit_model_normals = a.model_normals;
  p.models_dir = dataset.models_dir();
  p.model_normals = a.culling;
  if (a.model_normals && !a.culling)
    throw UsageError("--model-normals", "needs --back-face-culling");
  TrackingPredictor predictor(p);
  info.predictor = predictor.name();
  info.names = dataset.object_names();

  size_t total = dataset.frame_count();
  if (o.max_frames > 0 && o.max_frames < total) total = o.max_frames;
  std::cout << "track: " << a.dataset << " split " << a.split << ", " << total << " frames, "
            << dataset.objects().size() << " objects, detector " << a.model << std::endl;
  Progress bar("track", total);
  const EvalReport report =
      evaluate(dataset, predictor, o, [&](size_t done, size_t) { bar.update(done); });
  bar.finish();

  write_bop_csv(info.csv_path, report);
  nlohmann::json j = report_json(report, o, info);
  const TrackingStats& s = predictor.stats();
  j["tracking"] = tracking_json(s, a);
  write_json_file(a.out, j);
  std::cout << report_table(report, o, info);
  std::printf(
      "tracking: %d frames, %d detections (%.1f %% of frames), %d tracking losses\n"
      "tracking: per frame %.2f ms mean, %.2f ms median, %.2f ms p95 (%.0f FPS at the mean); "
      "detection %.1f ms mean\n",
      s.frames, s.detections, s.frames > 0 ? 100.0 * s.detections / s.frames : 0.0, s.losses,
      mean(s.track_ms), percentile(s.track_ms, 0.5), percentile(s.track_ms, 0.95),
      mean(s.track_ms) > 0 ? 1000.0 / mean(s.track_ms) : 0.0, mean(s.detection_ms));
  std::cout << "track: wrote " << a.out << " and " << info.csv_path << "\n";
  return kExitOk;
}

}  // namespace

const Command kTrackCommand{
    "track",
    "track objects through video scenes between detections, evaluated as pvn3d eval evaluates",
    track_command};

}  // namespace pvn3d::cli
