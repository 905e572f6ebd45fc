// What `pvn3d eval` and `pvn3d eval-merge` write for a finished evaluation: the BOP results CSV,
// the results JSON and the tables on stdout, from one function so that both write the same.
#pragma once

#include <string>

#include "host/eval/results_writer.h"

namespace pvn3d::cli {

void write_eval_outputs(const EvalReport& report, const EvalOptions& options,
                        const ReportInfo& info, const std::string& out);

}  // namespace pvn3d::cli
