// pvn3d eval-merge: the shards of `pvn3d eval --shard I/N` into the results one `pvn3d eval`
// process writes (host/eval/eval_shard.h).
#include <filesystem>
#include <iostream>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/cli/eval_outputs.h"
#include "host/eval/bop_names.h"
#include "host/eval/eval_shard.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

const char* const kEvalMergeUsage =
    "  eval-merge SHARD.json... [--out FILE (results.json)] [--csv FILE]   merge the shards of\n"
    "      pvn3d eval --shard I/N (all N, any order) into the outputs of one pvn3d eval run\n";

int eval_merge_command(int argc, char** argv) {
  const Args a("eval-merge", argc, argv, {{"--out", true}, {"--csv", true}});
  if (a.positional().empty()) {
    throw std::runtime_error("eval-merge: give the shard files (pvn3d eval --shard I/N --out F)");
  }
  MergedEvaluation m = merge_shards(a.positional());
  const std::string out = a.get("--out", "results.json");
  m.info.csv_path = a.get(
      "--csv",
      (fs::path(out).parent_path() / bop::results_csv_name(m.info.dataset, m.info.split)).string());
  std::cout << "eval-merge: " << a.positional().size() << " shards, " << m.report.frames
            << " frames, predictor " << m.info.predictor << "\n";
  write_eval_outputs(m.report, m.options, m.info, out);
  return 0;
}

}  // namespace pvn3d::cli
