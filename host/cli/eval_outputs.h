// What `pvn3d eval` and `pvn3d eval-merge` write for a finished evaluation: the BOP results CSV,
// the results JSON and the tables on stdout, from one function so that both write the same.
#pragma once

#include <set>
#include <string>

#include "host/eval/results_writer.h"

namespace pvn3d::cli {

// --symmetric SPEC of eval and track: models_info, ycbv, lm, none or object ids.
std::set<int> symmetric_ids(const std::string& spec, const bop::Dataset& d);
// The dataset folder's own name (bop::results_csv_name turns it into the toolkit's).
std::string dataset_name(const std::string& dir);

// `plot_dir` non-empty: also the PNGs of host/cli/eval_plots.h there (prepare_plot_dir first).
void write_eval_outputs(const EvalReport& report, const EvalOptions& options,
                        const ReportInfo& info, const std::string& out,
                        const std::string& plot_dir = "");

}  // namespace pvn3d::cli
