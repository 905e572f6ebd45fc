// pvn3d eval: run a pose predictor over a BOP dataset and write PVN3D's metrics per class
// (results JSON and a table on stdout) and the predictions as a BOP results CSV.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/cli/eval_outputs.h"
#include "host/cli/icp_models.h"
#include "host/cli/progress.h"
#include "host/eval/bop_names.h"
#include "host/eval/eval_shard.h"
#include "host/eval/evaluator.h"
#include "host/eval/results_writer.h"
#include "host/io/json_fields.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

const char* const kEvalUsage =
    "  eval --dataset DIR (--model M | --predictor gt | --predictions CSV) [options]   evaluate "
    "poses on a BOP dataset\n"
    "      --split NAME (test)  --models FOLDER (models_eval if present, else models)\n"
    "      --out FILE (results.json)  --csv FILE (pvn3dvk_DATASET-SPLIT.csv beside --out)\n"
    "      --symmetric models_info|ycbv|lm|none|ID,ID,... (models_info: objects with symmetries;\n"
    "        ycbv: PVN3D's 13,16,19,20,21; lm: 10,11)  --min-visib F (0)  --max-frames N (all)\n"
    "      --multi-instance (--model: every centre cluster an instance)  --device D\n"
    "      --icp (--model: refine every pose by ICP against the dataset's models)\n"
    "      the model's class c is the dataset's object id c\n"
    "      --predictions CSV (score any method's BOP19 results file instead of running a model)\n"
    "      --shard I/N (evaluate frames k with k % N == I, 0 <= I < N, and write the records to\n"
    "        --out for pvn3d eval-merge)  --no-bop19 (skip VSD, MSSD, MSPD and AR)\n"
    "      tables: PVN3D's ADD(S) AUCs and the BOP19 average recalls, per object and overall\n";

namespace {

std::set<int> symmetric_ids(const std::string& spec, const bop::Dataset& d) {
  std::set<int> ids;
  if (spec == "models_info") {
    for (const auto& [id, o] : d.objects())
      if (o.has_symmetry()) ids.insert(id);
  } else if (spec == "ycbv") {
    ids = {13, 16, 19, 20, 21};  // PVN3D ycb_sym_cls_ids (docs/pvn3d-notes.md 7.4), not BOP's
  } else if (spec == "lm") {
    ids = {10, 11};
  } else if (spec != "none") {
    for (double v : parse_number_list("--symmetric", spec)) {
      if (v < 0 || v != static_cast<int>(v)) {
        throw std::runtime_error("eval: --symmetric " + spec + ": expected object ids");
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

}  // namespace

int eval_command(int argc, char** argv) {
  const Args a("eval", argc, argv,
               {{"--dataset", true},
                {"--model", true},
                {"--predictor", true},
                {"--split", true},
                {"--models", true},
                {"--out", true},
                {"--csv", true},
                {"--symmetric", true},
                {"--min-visib", true},
                {"--max-frames", true},
                {"--multi-instance", false},
                {"--icp", false},
                {"--device", true},
                // BOP results files, shards, BOP19 metrics
                {"--predictions", true},
                {"--shard", true},
                {"--no-bop19", false}});
  if (!a.positional().empty())
    throw std::runtime_error("eval: unexpected '" + a.positional()[0] + "'");
  if (!a.has("--dataset")) throw std::runtime_error("eval: --dataset DIR is required");
  PredictorOptions p;
  if (a.has("--model")) {
    p.kind = "model";
    p.model_path = *a.get("--model");
    if (a.has("--predictor") && *a.get("--predictor") != "model") {
      throw std::runtime_error("eval: give either --model or --predictor, not both");
    }
  } else if (a.has("--predictor")) {
    p.kind = *a.get("--predictor");
  } else if (!a.has("--predictions")) {
    throw std::runtime_error("eval: --model M, --predictor gt or --predictions CSV is required");
  }
  if (a.has("--predictions")) {
    if (a.has("--model") || a.has("--predictor")) {
      throw std::runtime_error("eval: give one of --model, --predictor and --predictions");
    }
    p.kind = "csv";
    p.csv_path = *a.get("--predictions");
  }
  p.multi_instance = a.has("--multi-instance");
  p.device = a.get("--device", "");
  const std::string dir = *a.get("--dataset");
  const std::string split = a.get("--split", "test");
  const bop::Dataset dataset = bop::Dataset::open(dir, split, a.get("--models", ""));
  if (a.has("--icp")) {
    if (p.kind != "model") throw std::runtime_error("eval: --icp needs --model");
    if (dataset.models_dir().empty())
      throw std::runtime_error("eval: --icp: " + dir + " has no models");
    p.icp_model_points = load_icp_models(dataset.models_dir());
  }
  auto predictor = make_predictor(p, dataset);

  EvalOptions o;
  o.symmetric_obj_ids = symmetric_ids(a.get("--symmetric", "models_info"), dataset);
  o.min_visib_fract = a.number("--min-visib", 0.0);
  if (o.min_visib_fract < 0 || o.min_visib_fract > 1) {
    throw std::runtime_error("eval: --min-visib must be in [0, 1]");
  }
  o.max_frames = static_cast<size_t>(a.integer("--max-frames", 0, 0, 1LL << 40));
  o.bop19 = !a.has("--no-bop19");
  if (const auto shard = a.get("--shard")) {
    const auto [index, count] = parse_shard(*shard);
    o.shard_index = index;
    o.shard_count = count;
  }

  const std::string out = a.get("--out", "results.json");
  ReportInfo info;
  info.dataset = dataset_name(dir);
  info.split = split;
  info.predictor = predictor->name();
  info.names = dataset.object_names();
  info.csv_path = a.get(
      "--csv", (fs::path(out).parent_path() / bop::results_csv_name(info.dataset, split)).string());
  bool exact_split = true;
  bop::toolkit_split_name(split, &exact_split);
  if (!exact_split && !a.has("--csv") && !a.has("--shard")) {
    std::cerr << "eval: warning: the BOP toolkit cannot name split folder '" << split
              << "' in a results file name (METHOD_DATASET-SPLIT[-TYPE].csv); it will look for "
              << bop::toolkit_split_name(split) << "\n";
  }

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

  if (a.has("--shard")) {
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
    return 0;
  }
  write_eval_outputs(report, o, info, out);
  return 0;
}

void write_eval_outputs(const EvalReport& report, const EvalOptions& o, const ReportInfo& info,
                        const std::string& out) {
  write_bop_csv(info.csv_path, report);
  nlohmann::json j = report_json(report, o, info);
  j["confusions"] = confusions_json(report.confusions);
  j["confusion_reach_diameters"] = o.confusion_fraction;
  write_json_file(out, j);
  std::cout << report_table(report, o, info)
            << confusions_table(report.confusions, info, o.confusion_fraction) << "eval: wrote "
            << out << " and " << info.csv_path << "\n";
}

}  // namespace pvn3d::cli
