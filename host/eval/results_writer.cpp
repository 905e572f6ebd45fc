#include "host/eval/results_writer.h"
#include "host/io/file_error.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pvn3d {

namespace {

nlohmann::json metrics_json(const ClassMetrics& m) {
  return {{"instances", m.instances}, {"add_auc", m.add_auc},           {"adds_auc", m.adds_auc},
          {"add_s_auc", m.add_s_auc}, {"adds_below_2cm", m.adds_below}, {"add_0.1d", m.add_d},
          {"adds_0.1d", m.adds_d},    {"add_s_0.1d", m.add_s_d}};
}

std::string row(const std::string& label, const ClassMetrics& m) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-24s %6zu %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f\n",
                label.c_str(), m.instances, m.add_auc, m.adds_auc, m.add_s_auc, m.adds_below,
                m.add_d, m.adds_d, m.add_s_d);
  return buf;
}

nlohmann::json bop19_json(const EvalReport& report, const ReportInfo& info) {
  if (!report.has_bop19) return {{"computed", false}, {"reason", report.bop19_missing}};
  const bop19::Scores& b = report.bop19;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : b.objects) {
    nlohmann::json j = {{"obj_id", o.obj_id}, {"targets", o.targets}, {"ar", o.ar},
                        {"ar_vsd", o.ar_vsd}, {"ar_mssd", o.ar_mssd}, {"ar_mspd", o.ar_mspd}};
    const auto it = info.names.find(o.obj_id);
    if (it != info.names.end()) j["name"] = it->second;
    objects.push_back(j);
  }
  // Every scored estimate's errors, as the toolkit's errors_*.json hold them (mm, px; null for
  // the infinite MSSD of estimates whose centre is a diameter away).
  nlohmann::json estimates = nlohmann::json::array();
  auto number = [](double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(); };
  for (const auto& f : report.frame_results) {
    for (const auto& t : f.bop19.targets) {
      for (const auto& e : t.estimates) {
        nlohmann::json errors = nlohmann::json::array();
        for (const auto& g : e.errors)
          errors.push_back({{"gt_id", g.gt_index},
                            {"vsd", g.vsd},
                            {"mssd", number(g.mssd)},
                            {"mspd", number(g.mspd)}});
        estimates.push_back({{"scene_id", f.bop19.scene_id},
                             {"im_id", f.bop19.im_id},
                             {"obj_id", t.obj_id},
                             {"est_id", e.est_id},
                             {"score", e.score},
                             {"errors", errors}});
      }
    }
  }
  return {{"computed", true},
          {"rules",
           "BOP toolkit eval_bop19_pose.py: VSD delta 15 mm, tau and theta 0.05..0.5; "
           "MSSD 0.05..0.5 x diameter; MSPD 5..50 px x 640 / width; n_top -1"},
          {"ar", b.ar},
          {"ar_vsd", b.ar_vsd},
          {"ar_mssd", b.ar_mssd},
          {"ar_mspd", b.ar_mspd},
          {"targets", b.targets},
          {"images", b.images},
          {"recall_vsd", b.recall_vsd},
          {"recall_mssd", b.recall_mssd},
          {"recall_mspd", b.recall_mspd},
          {"objects", objects},
          {"estimates", estimates}};
}

}  // namespace

nlohmann::json report_json(const EvalReport& report, const EvalOptions& options,
                           const ReportInfo& info) {
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : report.classes) {
    nlohmann::json j = metrics_json(c);
    j["obj_id"] = c.obj_id;
    auto it = info.names.find(c.obj_id);
    if (it != info.names.end()) j["name"] = it->second;
    j["symmetric"] = options.symmetric_obj_ids.count(c.obj_id) != 0;
    classes.push_back(j);
  }
  size_t matched = 0;
  nlohmann::json instances = nlohmann::json::array();
  auto metres = [](double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(); };
  for (const auto& r : report.instances) {
    matched += r.matched;
    instances.push_back({{"scene_id", r.scene_id},
                         {"im_id", r.im_id},
                         {"gt_index", r.gt_index},
                         {"obj_id", r.obj_id},
                         {"matched", r.matched},
                         {"add", metres(r.add)},
                         {"adds", metres(r.adds)},
                         {"add_s", metres(r.add_s)}});
  }
  return {
      {"dataset", info.dataset},
      {"split", info.split},
      {"predictor", info.predictor},
      {"frames", report.frames},
      {"instances", report.instances.size()},
      {"instances_matched", matched},
      {"predictor_seconds", report.predictor_seconds},
      {"symmetric_obj_ids", options.symmetric_obj_ids},
      {"units",
       "distances in metres; AUC over [0, auc_max_distance_m] by the VOCap rule, "
       "0..100; other columns are percentages"},
      {"auc_max_distance_m", options.auc_max_distance},
      {"adds_threshold_m", options.adds_threshold},
      {"diameter_fraction", options.diameter_fraction},
      {"min_visib_fract", options.min_visib_fract},
      {"classes", classes},
      {"all", metrics_json(report.all)},
      {"mean", metrics_json(report.mean)},
      {"bop_csv", info.csv_path},
      {"bop19", bop19_json(report, info)},
      // Per ground-truth instance, metres; null where no prediction matched.
      {"instances_detail", instances},
  };
}

std::string report_table(const EvalReport& report, const EvalOptions& options,
                         const ReportInfo& info) {
  std::string out;
  char head[256];
  std::snprintf(head, sizeof head, "%-24s %6s %8s %8s %8s %8s %8s %8s %8s\n", "class", "n", "ADD",
                "ADD-S", "ADD(S)", "<2cm", "ADD.1d", "ADDS.1d", "(S).1d");
  out += head;
  for (const auto& c : report.classes) {
    std::string label = std::to_string(c.obj_id);
    auto it = info.names.find(c.obj_id);
    if (it != info.names.end()) label += " " + it->second;
    if (options.symmetric_obj_ids.count(c.obj_id)) label += " *";
    out += row(label, c);
  }
  out += row("ALL", report.all);
  out += row("MEAN", report.mean);
  char range[32];
  std::snprintf(range, sizeof range, "%g", options.auc_max_distance);
  out += std::string("(AUC over 0-") + range +
         " m by the VOCap rule; <2cm: % ADD-S < 2 cm; .1d: % below 0.1 x diameter; * symmetric: "
         "ADD(S) uses ADD-S)\n";
  out += bop19_table(report, info);
  return out;
}

std::string bop19_table(const EvalReport& report, const ReportInfo& info) {
  if (!report.has_bop19) return "BOP19: not computed (" + report.bop19_missing + ")\n";
  const bop19::Scores& b = report.bop19;
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-24s %6s %8s %8s %8s %8s\n", "BOP19 object", "targets", "AR",
                "AR_VSD", "AR_MSSD", "AR_MSPD");
  out += line;
  for (const auto& o : b.objects) {
    std::string label = std::to_string(o.obj_id);
    const auto it = info.names.find(o.obj_id);
    if (it != info.names.end()) label += " " + it->second;
    std::snprintf(line, sizeof line, "%-24s %6zu %8.4f %8.4f %8.4f %8.4f\n", label.c_str(),
                  o.targets, o.ar, o.ar_vsd, o.ar_mssd, o.ar_mspd);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-24s %6zu %8.4f %8.4f %8.4f %8.4f\n", "ALL", b.targets, b.ar,
                b.ar_vsd, b.ar_mssd, b.ar_mspd);
  out += line;
  out += "(BOP19 average recall by the BOP toolkit's rules, 0..1; AR = mean of the three)\n";
  return out;
}

void write_bop_csv(const std::string& path, const EvalReport& report) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "cannot create");
  out << "scene_id,im_id,obj_id,score,R,t,time\n";
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  for (const auto& f : report.predictions) {
    for (const auto& p : f.poses) {
      std::string line = std::to_string(f.scene_id) + "," + std::to_string(f.im_id) + "," +
                         std::to_string(p.obj_id) + "," + num(p.score) + ",";
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          line += num(p.R(r, c)) + (r == 2 && c == 2 ? "," : " ");
      for (int k = 0; k < 3; ++k)
        line += num(p.t[k] * 1000.0) + (k == 2 ? "," : " ");  // metres -> BOP millimetres
      line += num(f.seconds) + "\n";
      out << line;
    }
  }
  if (!out.flush()) throw FileError(path, "write failed");
}

nlohmann::json confusions_json(const std::vector<Confusion>& confusions) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : confusions)
    out.push_back({{"gt_obj_id", c.gt_obj_id},
                   {"predicted_obj_id", c.predicted_obj_id},
                   {"instances", c.instances},
                   {"confused", c.confused},
                   {"rate_percent", c.rate()}});
  return out;
}

std::string confusions_table(const std::vector<Confusion>& confusions, const ReportInfo& info,
                             double fraction) {
  auto label = [&](int id) {
    const auto it = info.names.find(id);
    return std::to_string(id) + (it == info.names.end() ? "" : " " + it->second);
  };
  char head[160];
  std::snprintf(head, sizeof head,
                "confusions (a pose of another class within %g x diameter of an instance's "
                "centre):",
                fraction);
  std::string out = head;
  if (confusions.empty()) return out + " none\n";
  out += "\n";
  for (const auto& c : confusions) {
    char line[200];
    std::snprintf(line, sizeof line, "  %s -> %s: %zu of %zu instances (%.1f%%)\n",
                  label(c.gt_obj_id).c_str(), label(c.predicted_obj_id).c_str(), c.confused,
                  c.instances, c.rate());
    out += line;
  }
  return out;
}

}  // namespace pvn3d
