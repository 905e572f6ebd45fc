// pvn3d eval: run a pose predictor over a BOP dataset (or read any method's BOP results CSV) and
// write PVN3D's metrics and the BOP19 average recalls per object (results JSON and tables on
// stdout) and the predictions as a BOP results CSV; or, with --shard I/N, one shard's records
// for pvn3d eval-merge.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/eval_outputs.h"
#include "host/cli/eval_plots.h"
#include "host/cli/icp_models.h"
#include "host/cli/output_paths.h"
#include "host/cli/precision_option.h"
#include "host/cli/progress.h"
#include "host/eval/bop_names.h"
#include "host/eval/confidence_report.h"
#include "host/eval/eval_shard.h"
#include "host/eval/evaluator.h"
#include "host/eval/occlusion_report.h"
#include "host/eval/results_writer.h"
#include "host/io/file_error.h"
#include "host/io/json_fields.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "runtime/device_info.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

std::set<int> symmetric_ids(const std::string& spec, const bop::Dataset& d) {
  std::set<int> ids;
  if (spec == "models_info") {
    for (const auto& [id, o] : d.objects())
      if (o.has_symmetry()) ids.insert(id);
  } else if (spec == "ycbv") {
    ids = {13, 16, 19, 20, 21};  // PVN3D's ycb_sym_cls_ids (docs/pvn3d-notes.md), not BOP's list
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

// The dataset folder's own name (bop::results_csv_name turns it into the toolkit's).
std::string dataset_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string n = fs::absolute(p).filename().string();
  return n.empty() ? "dataset" : n;
}

namespace {

struct EvalArgs {
  std::string dataset, model, predictor, predictions, split = "test", models, out = "results.json",
                                                      csv, symmetric = "models_info", device, shard,
                                                      plot, precision = "auto";
  double min_visib = 0, min_confidence = 0;
  long long max_frames = 0, min_votes = 0, max_instances = 4;
  bool multi_instance = false, icp = false, no_bop19 = false, gt_masks = false;
};

// Which predictor the options name: exactly one of --model, --predictor and --predictions.
PredictorOptions predictor_options(const EvalArgs& e, bool model, bool predictor,
                                   bool predictions) {
  PredictorOptions p;
  // `--model M --predictor model` names one predictor twice, which is fine.
  const bool same = model && predictor && e.predictor == "model";
  const int named = static_cast<int>(model) + static_cast<int>(predictor && !same) +
                    static_cast<int>(predictions);
  if (named > 1)
    throw UsageError(model ? "--model" : "--predictor",
                     "give one of --model, --predictor and --predictions");
  if (model) {
    p.kind = "model";
    p.model_path = e.model;
  } else if (predictor) {
    p.kind = e.predictor;
    if (p.kind == "model") throw UsageError("--predictor", "model needs --model M");
  } else if (predictions) {
    p.kind = "csv";
    p.csv_path = e.predictions;
  } else {
    throw UsageError("--model", "--model M, --predictor gt or --predictions CSV is required");
  }
  if (e.icp && p.kind != "model") throw UsageError("--icp", "needs --model");
  if (e.gt_masks && p.kind != "model") throw UsageError("--gt-masks", "needs --model");
  p.gt_masks = e.gt_masks;
  p.multi_instance = e.multi_instance;
  p.min_confidence = e.min_confidence;
  p.min_instance_votes = static_cast<int>(e.min_votes);
  p.max_instances_per_class = static_cast<int>(e.max_instances);
  p.device = e.device;
  p.precision = parse_precision_option(e.precision);
  return p;
}

// The --min-confidence help names the default.
static_assert(kDefaultMinConfidence == 0.2);

int eval_command(int argc, char** argv) {
  CLI::App app{kEvalCommand.summary, "pvn3d eval"};
  configure_app(app,
                "One of --model M, --predictor gt and --predictions CSV is required; the model's "
                "class c is the dataset's object id c.\nTables: PVN3D's ADD(S) AUCs and the BOP19 "
                "average recalls (VSD, MSSD, MSPD), per object and overall.\n" +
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
  CLI::Option* predictions_option =
      app.add_option("--predictions", e.predictions,
                     "score any method's BOP19 results file instead of running a model")
          ->type_name("CSV");
  app.add_option("--split", e.split, "the split to read (test)")->type_name("NAME");
  app.add_option("--models", e.models, "the models folder (models_eval if present, else models)")
      ->type_name("FOLDER");
  app.add_option("--out", e.out, "the results JSON, or the shard's records (results.json)")
      ->type_name("FILE");
  CLI::Option* csv =
      app.add_option("--csv", e.csv,
                     "the BOP results CSV (METHOD_DATASET-SPLIT.csv as the BOP toolkit parses it, "
                     "beside --out)")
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
  CLI::Option* shard_option =
      app.add_option("--shard", e.shard,
                     "evaluate frames k with k % N == I (0 <= I < N) and write their records to "
                     "--out for pvn3d eval-merge")
          ->type_name("I/N");
  app.add_flag("--no-bop19", e.no_bop19, "skip VSD, MSSD, MSPD and AR");
  app.add_flag("--multi-instance", e.multi_instance,
               "with --model: every centre cluster an instance");
  app.add_flag("--icp", e.icp,
               "with --model: refine every pose by ICP against the dataset's models");
  app.add_flag("--gt-masks", e.gt_masks,
               "with --model: vote within the dataset's instance masks (mask_visib) instead of "
               "the predicted segmentation, to tell segmentation errors from voting errors");
  app.add_option("--min-votes", e.min_votes,
                 "with --multi-instance: votes a cluster needs (0: 3 per 1024 points sampled)")
      ->type_name("N")
      ->transform(integer_in(0, 1 << 20));
  app.add_option("--max-instances", e.max_instances,
                 "with --multi-instance: instances per class at most (4)")
      ->type_name("N")
      ->transform(integer_in(1, 16));
  CLI::Option* min_confidence_option =
      app.add_option("--min-confidence", e.min_confidence,
                     "with --model: drop poses below this confidence before scoring (0: keep all, "
                     "and the confidence table is stated at estimate's default, 0.2)")
          ->type_name("F")
          ->check(number_in(0, 1));
  add_precision_option(app, e.precision);
  app.add_option("--device", e.device, "device index or name substring (default: PVN3D_DEVICE)")
      ->type_name("D");
  CLI::Option* plot_option =
      app.add_option("--plot", e.plot,
                     "write PNGs there: accuracy against the ADD-S and ADD(S) thresholds per "
                     "class, the confidence histograms, the accuracy by occlusion")
          ->type_name("DIR");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  PredictorOptions p = predictor_options(
      e, model_option->count() > 0, predictor_option->count() > 0, predictions_option->count() > 0);
  if (!e.device.empty()) select_device(list_devices(), e.device, "--device");

  EvalOptions o;
  o.min_visib_fract = e.min_visib;
  o.max_frames = static_cast<size_t>(e.max_frames);
  o.bop19 = !e.no_bop19;
  o.confidence_threshold = *min_confidence_option ? e.min_confidence : kDefaultMinConfidence;
  if (*shard_option) {
    try {
      const auto [index, count] = parse_shard(e.shard);
      o.shard_index = index;
      o.shard_count = count;
    } catch (const std::exception& ex) {
      throw UsageError("--shard", ex.what());
    }
  }

  const std::string dir = e.dataset;
  const std::string split = e.split;
  const std::string out = e.out;
  ReportInfo info;
  info.dataset = dataset_name(dir);
  info.split = split;
  info.csv_path =
      *csv ? e.csv
           : (fs::path(out).parent_path() / bop::results_csv_name(info.dataset, split)).string();
  bool exact_split = true;
  bop::toolkit_split_name(split, &exact_split);
  if (!exact_split && !*csv && !*shard_option) {
    std::cerr << "eval: warning: the BOP toolkit cannot name split folder '" << split
              << "' in a results file name (METHOD_DATASET-SPLIT[-TYPE].csv); it will look for "
              << bop::toolkit_split_name(split) << "\n";
  }
  // Before the dataset and model are read and any frame is evaluated: a missing output folder
  // used to surface after the last frame, losing the whole evaluation.
  if (*shard_option)
    check_outputs({{"--out", out}});
  else
    check_outputs({{"--out", out}, {*csv ? "--csv" : "--csv (default)", info.csv_path}});
  if (*plot_option && *shard_option)
    throw UsageError("--plot", "plot the merged shards (pvn3d eval-merge --plot DIR)");
  if (*plot_option) prepare_plot_dir(e.plot);

  const bop::Dataset dataset = bop::Dataset::open(dir, split, e.models);
  if (e.icp) {
    if (dataset.models_dir().empty()) throw FileError(dir, "no models folder (--icp)");
    p.icp_model_points = load_icp_models(dataset.models_dir(), "--icp");
  }
  auto predictor = make_predictor(p, dataset);
  o.symmetric_obj_ids = symmetric_ids(e.symmetric, dataset);
  info.predictor = predictor->name();
  info.names = dataset.object_names();

  size_t total = dataset.frame_count();
  if (o.max_frames > 0 && o.max_frames < total) total = o.max_frames;
  const size_t frames_total = total;
  if (o.shard_count > 1)
    total = total > o.shard_index ? (total - o.shard_index - 1) / o.shard_count + 1 : 0;
  std::cout << "eval: " << dir << " split " << split << ", " << total << " frames, "
            << dataset.objects().size() << " objects, predictor " << predictor->name()
            << std::endl;  // before the progress line on stderr
  Progress bar("eval", total);
  const EvalReport report =
      evaluate(dataset, *predictor, o, [&](size_t done, size_t) { bar.update(done); });
  bar.finish();

  if (*shard_option) {
    ShardContext c;
    c.options = o;
    c.info = info;
    for (const auto& [id, obj] : dataset.objects())
      c.diameters_mm[id] = obj.diameter_mm;
    c.frames_total = frames_total;
    write_json_file(out, shard_json(report, c));
    std::cout << "eval: shard " << o.shard_index << "/" << o.shard_count << ": " << report.frames
              << " of " << frames_total << " frames; wrote " << out
              << " (merge the shards with pvn3d eval-merge)\n";
    return kExitOk;
  }
  write_eval_outputs(report, o, info, out, e.plot);
  return kExitOk;
}

}  // namespace

void write_eval_outputs(const EvalReport& report, const EvalOptions& o, const ReportInfo& info,
                        const std::string& out, const std::string& plot_dir) {
  write_bop_csv(info.csv_path, report);
  nlohmann::json j = report_json(report, o, info);
  j["confusions"] = confusions_json(report.confusions);
  j["confusion_reach_diameters"] = o.confusion_fraction;
  const ConfidenceReport confidence =
      confidence_report(report.frame_results, o.adds_threshold, o.confidence_threshold);
  j["confidence"] = confidence_json(confidence);
  const OcclusionReport occlusion = occlusion_report(report.instances, o);
  j["occlusion"] = occlusion_json(occlusion);
  j["poses"] = poses_json(report.frame_results);
  write_json_file(out, j);
  if (!plot_dir.empty()) write_eval_plots(plot_dir, report, o, info.names, confidence, occlusion);
  std::cout << report_table(report, o, info)
            << confusions_table(report.confusions, info, o.confusion_fraction)
            << confidence_table(confidence, info.names) << occlusion_table(occlusion, o)
            << "eval: wrote " << out << " and " << info.csv_path
            << (plot_dir.empty() ? "" : " and the plots in " + plot_dir) << "\n";
}

const Command kEvalCommand{
    "eval",
    "evaluate poses on a BOP dataset: ADD(S), ADD-S and the BOP19 recalls per object, BOP CSV",
    eval_command};

}  // namespace pvn3d::cli
