// Writing an EvalReport: the per-class tables as JSON and as a text table, and the predictions
// as a BOP19 results CSV (docs/bop-notes.md section 5:
// scene_id,im_id,obj_id,score,R,t,time with R row-major, t in millimetres, time in seconds per
// image, the same on every row of an image).
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "host/eval/confusion.h"
#include "host/eval/evaluator.h"

namespace pvn3d {

struct ReportInfo {
  std::string dataset, split, predictor, csv_path;
  std::map<int, std::string> names;  // obj_id -> name, where known
};

nlohmann::json report_json(const EvalReport& report, const EvalOptions& options,
                           const ReportInfo& info);
std::string report_table(const EvalReport& report, const EvalOptions& options,
                         const ReportInfo& info);
// The BOP19 rows (per object and ALL) of report_table, or the reason they are missing.
std::string bop19_table(const EvalReport& report, const ReportInfo& info);
void write_bop_csv(const std::string& path, const EvalReport& report);
// [{gt_obj_id, predicted_obj_id, instances, confused, rate_percent}] and its text lines ("none"
// when the list is empty).
nlohmann::json confusions_json(const std::vector<Confusion>& confusions);
std::string confusions_table(const std::vector<Confusion>& confusions, const ReportInfo& info,
                             double fraction);

}  // namespace pvn3d
