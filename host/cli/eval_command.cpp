// pvn3d eval: run a pose predictor over a BOP dataset and write PVN3D's metrics per class
// (results JSON and a table on stdout) and the predictions as a BOP results CSV.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/icp_models.h"
#include "host/cli/output_paths.h"
#include "host/cli/progress.h"
#include "host/eval/evaluator.h"
#include "host/eval/results_writer.h"
#include "host/io/file_error.h"
#include "host/io/json_fields.h"
#include "runtime/context.h"
#include "runtime/device_info.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

namespace {

std::set<int> symmetric_ids(const std::string& spec, const bop::Dataset& d) {
  std::set<int> ids;
  if (spec == "models_info") {
    for (const auto& [id, o] : d.objects())
      if (o.has_symmetry()) ids.insert(id);
  } else if (spec == "ycbv") {
    ids = {13, 16, 19, 20, 21};  // PVN3D ycb_sym_cls_ids (spec section 5.4), not BOP's list
  } else if (spec == "lm") {
    ids = {10, 11};
  } else if (spec != "none") {
    for (double v : parse_number_list("--symmetric", spec)) {
      if (v < 0 || v != static_cast<int>(v)) {
        throw UsageError("--symmetric",
                         "expected models_info, ycbv, lm, none or object ids, got '" + spec + "'");
      }
      ids.insert(static_cast<int>(v));
    }
  }
  return ids;
}

std::string dataset_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string n = fs::absolute(p).filename().string();
  return n.empty() ? "dataset" : n;
}

struct EvalArgs {
  std::string dataset, model, predictor, split = "test", models, out = "results.json", csv,
                                         symmetric = "models_info", device;
  double min_visib = 0;
  long long max_frames = 0;
  bool multi_instance = false, icp = false;
};

int eval_command(int argc, char** argv) {
  CLI::App app{kEvalCommand.summary, "pvn3d eval"};
  configure_app(app,
                "--model M or --predictor gt is required; the model's class c is the "
                "dataset's object id c\n" +
                    exit_status_footer());
  EvalArgs e;
  app.add_option("--dataset", e.dataset, "the BOP dataset folder")->type_name("DIR")->required();
  CLI::Option* model_option =
      app.add_option("--model", e.model, "run this model file")->type_name("M");
  CLI::Option* predictor_option =
      app.add_option("--predictor", e.predictor,
                     "gt: the ground truth fed back as predictions (scores 100)")
          ->type_name("gt")
          ->check(one_of({"gt", "model"}));
  app.add_option("--split", e.split, "the split to read (test)")->type_name("NAME");
  app.add_option("--models", e.models, "the models folder (models_eval if present, else models)")
      ->type_name("FOLDER");
  app.add_option("--out", e.out, "the results JSON (results.json)")->type_name("FILE");
  CLI::Option* csv =
      app.add_option("--csv", e.csv, "the BOP results CSV (pvn3dvk_DATASET-SPLIT.csv beside --out)")
          ->type_name("FILE");
  app.add_option("--symmetric", e.symmetric,
                 "models_info (objects with symmetries), ycbv (PVN3D's 13,16,19,20,21), lm "
                 "(10,11), none or ID,ID,...")
      ->type_name("SPEC");
  app.add_option("--min-visib", e.min_visib, "skip instances less visible than this (0)")
      ->type_name("F")
      ->check(number_in(0, 1));
  app.add_option("--max-frames", e.max_frames, "evaluate at most N frames (0: all)")
      ->type_name("N")
      ->transform(integer_in(0, 1LL << 40));
  app.add_flag("--multi-instance", e.multi_instance,
               "with --model: every centre cluster an instance");
  app.add_flag("--icp", e.icp,
               "with --model: refine every pose by ICP against the dataset's models");
  app.add_option("--device", e.device, "device index or name substring (default: PVN3D_DEVICE)")
      ->type_name("D");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  PredictorOptions p;
  if (*model_option) {
    p.kind = "model";
    p.model_path = e.model;
    if (*predictor_option && e.predictor != "model")
      throw UsageError("--model", "give either --model or --predictor, not both");
  } else if (*predictor_option) {
    p.kind = e.predictor;
    if (p.kind == "model") throw UsageError("--predictor", "model needs --model M");
  } else {
    throw UsageError("--model", "--model M or --predictor gt is required");
  }
  if (e.icp && p.kind != "model") throw UsageError("--icp", "needs --model");
  p.multi_instance = e.multi_instance;
  p.device = e.device;
  if (!e.device.empty()) select_device(list_devices(), e.device, "--device");
  const std::string dir = e.dataset;
  const std::string split = e.split;
  const std::string out = e.out;
  ReportInfo info;
  info.dataset = dataset_name(dir);
  info.split = split;
  info.csv_path =
      *csv ? e.csv
           : (fs::path(out).parent_path() / ("pvn3dvk_" + info.dataset + "-" + split + ".csv"))
                 .string();
  // Before the dataset and model are read and any frame is evaluated: a missing output folder
  // used to surface after the last frame, losing the whole evaluation.
  check_outputs({{"--out", out}, {*csv ? "--csv" : "--csv (default)", info.csv_path}});

  const bop::Dataset dataset = bop::Dataset::open(dir, split, e.models);
  if (e.icp) {
    if (dataset.models_dir().empty()) throw FileError(dir, "no models folder (--icp)");
    p.icp_model_points = load_icp_models(dataset.models_dir(), "--icp");
  }
  auto predictor = make_predictor(p, dataset);

  EvalOptions o;
  o.symmetric_obj_ids = symmetric_ids(e.symmetric, dataset);
  o.min_visib_fract = e.min_visib;
  o.max_frames = static_cast<size_t>(e.max_frames);

  info.predictor = predictor->name();
  info.names = dataset.object_names();

  size_t total = dataset.frame_count();
  if (o.max_frames > 0 && o.max_frames < total) total = o.max_frames;
  std::cout << "eval: " << dir << " split " << split << ", " << total << " frames, "
            << dataset.objects().size() << " objects, predictor " << predictor->name()
            << std::endl;  // before the progress line on stderr
  Progress bar("eval", total);
  const EvalReport report =
      evaluate(dataset, *predictor, o, [&](size_t done, size_t) { bar.update(done); });
  bar.finish();

  constexpr double kConfusionReach = 0.25;  // x diameter (host/eval/confusion.h)
  const auto confusions = count_confusions(dataset, report.predictions, kConfusionReach);
  write_bop_csv(info.csv_path, report);
  nlohmann::json j = report_json(report, o, info);
  j["confusions"] = confusions_json(confusions);
  j["confusion_reach_diameters"] = kConfusionReach;
  write_json_file(out, j);
  std::cout << report_table(report, o, info) << confusions_table(confusions, info, kConfusionReach)
            << "eval: wrote " << out << " and " << info.csv_path << "\n";
  return kExitOk;
}

}  // namespace

const Command kEvalCommand{
    "eval", "evaluate poses on a BOP dataset: ADD(S) and ADD-S per class, BOP CSV", eval_command};

}  // namespace pvn3d::cli
