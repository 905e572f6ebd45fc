// pvn3d eval-merge: the shards of `pvn3d eval --shard I/N` into the results one `pvn3d eval`
// process writes (host/eval/eval_shard.h).
#include <filesystem>
#include <iostream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/eval_outputs.h"
#include "host/cli/eval_plots.h"
#include "host/cli/output_paths.h"
#include "host/eval/bop_names.h"
#include "host/eval/eval_shard.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

namespace {

int eval_merge_command(int argc, char** argv) {
  CLI::App app{kEvalMergeCommand.summary, "pvn3d eval-merge"};
  configure_app(app, exit_status_footer());
  std::vector<std::string> shards;
  std::string out = "results.json", csv, plot;
  app.add_option("SHARD", shards, "the shard files of pvn3d eval --shard I/N --out F (all N)")
      ->required();
  app.add_option("--out", out, "the results JSON (results.json)")->type_name("FILE");
  CLI::Option* csv_option =
      app.add_option("--csv", csv, "the BOP results CSV (named for the BOP toolkit beside --out)")
          ->type_name("FILE");
  app.add_option("--plot", plot, "write the PNGs of pvn3d eval --plot there")->type_name("DIR");
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  std::vector<NamedPath> inputs;
  for (const std::string& s : shards)
    inputs.push_back({"SHARD", s});
  MergedEvaluation m = merge_shards(shards);
  m.info.csv_path =
      *csv_option
          ? csv
          : (fs::path(out).parent_path() / bop::results_csv_name(m.info.dataset, m.info.split))
                .string();
  check_outputs({{"--out", out}, {*csv_option ? "--csv" : "--csv (default)", m.info.csv_path}},
                inputs);
  if (!plot.empty()) prepare_plot_dir(plot);
  std::cout << "eval-merge: " << shards.size() << " shards, " << m.report.frames
            << " frames, predictor " << m.info.predictor << "\n";
  write_eval_outputs(m.report, m.options, m.info, out, plot);
  return kExitOk;
}

}  // namespace

const Command kEvalMergeCommand{
    "eval-merge",
    "merge the shards of pvn3d eval --shard I/N into the outputs of one pvn3d eval run",
    eval_merge_command};

}  // namespace pvn3d::cli
