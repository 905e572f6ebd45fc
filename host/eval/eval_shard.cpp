#include "host/eval/eval_shard.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/io/json_fields.h"

namespace pvn3d {

namespace {

constexpr const char* kFormat = "pvn3d eval shard";
constexpr int kVersion = 3;  // 2: pose_adds and each pose's evidence; 3: visib_fract

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
double null_is_inf(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<double>::infinity() : v.get<double>();
}

nlohmann::json options_json(const EvalOptions& o) {
  return {{"symmetric_obj_ids", o.symmetric_obj_ids},
          {"auc_max_distance", o.auc_max_distance},
          {"adds_threshold", o.adds_threshold},
          {"diameter_fraction", o.diameter_fraction},
          {"min_visib_fract", o.min_visib_fract},
          {"max_frames", o.max_frames},
          {"bop19", o.bop19},
          {"confusion_fraction", o.confusion_fraction},
          {"confidence_threshold", o.confidence_threshold}};
}

EvalOptions options_from(const nlohmann::json& j) {
  EvalOptions o;
  o.symmetric_obj_ids = j.at("symmetric_obj_ids").get<std::set<int>>();
  o.auc_max_distance = j.at("auc_max_distance").get<double>();
  o.adds_threshold = j.at("adds_threshold").get<double>();
  o.diameter_fraction = j.at("diameter_fraction").get<double>();
  o.min_visib_fract = j.at("min_visib_fract").get<double>();
  o.max_frames = j.at("max_frames").get<size_t>();
  o.bop19 = j.at("bop19").get<bool>();
  o.confusion_fraction = j.at("confusion_fraction").get<double>();
  o.confidence_threshold = j.at("confidence_threshold").get<double>();
  return o;
}

nlohmann::json pose_json(const PosePrediction& p) {
  std::vector<double> R, t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      R.push_back(p.R(r, c));
    t.push_back(p.t[r]);
  }
  nlohmann::json evidence = nlohmann::json::object();
  for (const auto& [name, value] : p.evidence)
    evidence[name] = finite_or_null(value);
  return {{"obj_id", p.obj_id}, {"R", R}, {"t", t}, {"score", p.score}, {"evidence", evidence}};
}

PosePrediction pose_from(const nlohmann::json& j) {
  PosePrediction p;
  p.obj_id = j.at("obj_id").get<int>();
  const auto R = j.at("R").get<std::vector<double>>();
  const auto t = j.at("t").get<std::vector<double>>();
  if (R.size() != 9 || t.size() != 3) throw Error("a pose needs 9 + 3 numbers");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      p.R(r, c) = R[3 * r + c];
    p.t[r] = t[r];
  }
  p.score = j.at("score").get<double>();
  const auto& evidence = j.at("evidence");
  if (!evidence.is_object()) throw Error("a pose's evidence must be an object");
  for (const auto& [name, value] : evidence.items())
    p.evidence[name] = value.is_null() ? std::nan("") : value.get<double>();
  return p;
}

nlohmann::json frame_json(const FrameEvaluation& f) {
  nlohmann::json poses = nlohmann::json::array(), instances = nlohmann::json::array(),
                 targets = nlohmann::json::array();
  for (const auto& p : f.predictions.poses)
    poses.push_back(pose_json(p));
  for (const auto& r : f.instances)
    instances.push_back({{"gt_index", r.gt_index},
                         {"obj_id", r.obj_id},
                         {"matched", r.matched},
                         {"add", finite_or_null(r.add)},
                         {"adds", finite_or_null(r.adds)},
                         {"add_s", finite_or_null(r.add_s)},
                         {"visib_fract", finite_or_null(r.visib_fract)}});
  for (const auto& t : f.bop19.targets) {
    nlohmann::json ests = nlohmann::json::array();
    for (const auto& e : t.estimates) {
      nlohmann::json errs = nlohmann::json::array();
      for (const auto& g : e.errors)
        errs.push_back({{"gt_index", g.gt_index},
                        {"vsd", g.vsd},
                        {"mssd", finite_or_null(g.mssd)},
                        {"mspd", finite_or_null(g.mspd)}});
      ests.push_back({{"est_id", e.est_id}, {"score", e.score}, {"errors", errs}});
    }
    targets.push_back({{"obj_id", t.obj_id},
                       {"inst_count", t.inst_count},
                       {"valid_gt", t.valid_gt},
                       {"estimates", ests}});
  }
  nlohmann::json adds = nlohmann::json::array();
  for (double d : f.pose_adds)
    adds.push_back(finite_or_null(d));
  nlohmann::json inst = nlohmann::json::array(), conf = nlohmann::json::array();
  for (const auto& [id, n] : f.confusions.instances)
    inst.push_back({id, n});
  for (const auto& [pair, n] : f.confusions.confused)
    conf.push_back({pair.first, pair.second, n});
  return {{"index", f.index},
          {"scene_id", f.predictions.scene_id},
          {"im_id", f.predictions.im_id},
          {"seconds", f.predictions.seconds},
          {"poses", poses},
          {"instances", instances},
          {"pose_adds", adds},
          {"bop19", {{"width", f.bop19.width}, {"targets", targets}}},
          {"confusions", {{"instances", inst}, {"confused", conf}}}};
}

FrameEvaluation frame_from(const nlohmann::json& j) {
  FrameEvaluation f;
  f.index = j.at("index").get<size_t>();
  f.predictions.scene_id = j.at("scene_id").get<int>();
  f.predictions.im_id = j.at("im_id").get<int>();
  f.predictions.seconds = j.at("seconds").get<double>();
  for (const auto& p : j.at("poses"))
    f.predictions.poses.push_back(pose_from(p));
  for (const auto& d : j.at("pose_adds"))
    f.pose_adds.push_back(null_is_inf(d));
  if (f.pose_adds.size() != f.predictions.poses.size())
    throw Error("pose_adds has " + std::to_string(f.pose_adds.size()) + " entries for " +
                std::to_string(f.predictions.poses.size()) + " poses");
  for (const auto& r : j.at("instances")) {
    InstanceResult i;
    i.scene_id = f.predictions.scene_id;
    i.im_id = f.predictions.im_id;
    i.gt_index = r.at("gt_index").get<int>();
    i.obj_id = r.at("obj_id").get<int>();
    i.matched = r.at("matched").get<bool>();
    i.add = null_is_inf(r.at("add"));
    i.adds = null_is_inf(r.at("adds"));
    i.add_s = null_is_inf(r.at("add_s"));
    const auto& visib = r.at("visib_fract");
    i.visib_fract = visib.is_null() ? std::nan("") : visib.get<double>();
    f.instances.push_back(i);
  }
  const auto& b = j.at("bop19");
  f.bop19.scene_id = f.predictions.scene_id;
  f.bop19.im_id = f.predictions.im_id;
  f.bop19.width = b.at("width").get<int>();
  for (const auto& t : b.at("targets")) {
    bop19::Target target;
    target.obj_id = t.at("obj_id").get<int>();
    target.inst_count = t.at("inst_count").get<int>();
    target.valid_gt = t.at("valid_gt").get<std::vector<int>>();
    for (const auto& e : t.at("estimates")) {
      bop19::Estimate est;
      est.est_id = e.at("est_id").get<int>();
      est.score = e.at("score").get<double>();
      for (const auto& g : e.at("errors")) {
        bop19::GtErrors ge;
        ge.gt_index = g.at("gt_index").get<int>();
        ge.vsd = g.at("vsd").get<std::vector<double>>();
        ge.mssd = null_is_inf(g.at("mssd"));
        ge.mspd = null_is_inf(g.at("mspd"));
        est.errors.push_back(std::move(ge));
      }
      target.estimates.push_back(std::move(est));
    }
    f.bop19.targets.push_back(std::move(target));
  }
  const auto& c = j.at("confusions");
  for (const auto& e : c.at("instances"))
    f.confusions.instances[e.at(0).get<int>()] = e.at(1).get<size_t>();
  for (const auto& e : c.at("confused"))
    f.confusions.confused[{e.at(0).get<int>(), e.at(1).get<int>()}] = e.at(2).get<size_t>();
  return f;
}

// Everything that must agree between the shards of one evaluation.
nlohmann::json identity_json(const ShardContext& c, const std::string& bop19_missing,
                             size_t shard_count) {
  nlohmann::json names = nlohmann::json::object(), diameters = nlohmann::json::object();
  for (const auto& [id, n] : c.info.names)
    names[std::to_string(id)] = n;
  for (const auto& [id, d] : c.diameters_mm)
    diameters[std::to_string(id)] = d;
  return {{"dataset", c.info.dataset},          {"split", c.info.split},
          {"predictor", c.info.predictor},      {"names", names},
          {"options", options_json(c.options)}, {"diameters_mm", diameters},
          {"bop19_missing", bop19_missing},     {"frames_total", c.frames_total},
          {"shard_count", shard_count}};
}

}  // namespace

std::pair<size_t, size_t> parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) {
      throw Error("--shard " + text + ": expected I/N with whole numbers");
    }
    return static_cast<size_t>(std::stoul(s));
  };
  if (slash == std::string::npos) throw Error("--shard " + text + ": expected I/N");
  const size_t i = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (n < 1 || i >= n) {
    throw Error("--shard " + text + ": need 0 <= I < N (shards are numbered from 0)");
  }
  return {i, n};
}

nlohmann::json shard_json(const EvalReport& report, const ShardContext& context) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : report.frame_results)
    frames.push_back(frame_json(f));
  return {{"format", kFormat},
          {"version", kVersion},
          {"shard_index", context.options.shard_index},
          {"evaluation", identity_json(context, report.bop19_missing, context.options.shard_count)},
          {"frames", frames}};
}

MergedEvaluation merge_shards(const std::vector<std::string>& paths) {
  if (paths.empty()) throw Error("merge: no shard files given");
  nlohmann::json identity;
  std::string first;
  std::vector<FrameEvaluation> frames;
  std::set<size_t> shards_seen, indices;
  size_t shard_count = 0, frames_total = 0;
  for (const std::string& path : paths) {
    const nlohmann::json j = read_json_file(path);
    try {
      if (!j.is_object() || j.value("format", "") != kFormat) {
        throw Error("not a pvn3d eval shard (written by pvn3d eval --shard I/N)");
      }
      if (j.at("version").get<int>() != kVersion) {
        throw Error("shard format version " + j.at("version").dump() +
                    " is not supported (this build reads " + std::to_string(kVersion) + ")");
      }
      const nlohmann::json& id = j.at("evaluation");
      if (identity.is_null()) {
        identity = id;
        first = path;
        shard_count = id.at("shard_count").get<size_t>();
        frames_total = id.at("frames_total").get<size_t>();
      } else if (id != identity) {
        throw Error("belongs to another evaluation than " + first +
                    " (options, dataset, predictor or shard count differ)");
      }
      const size_t shard = j.at("shard_index").get<size_t>();
      if (shard >= shard_count) throw Error("shard index out of range");
      if (!shards_seen.insert(shard).second) {
        throw Error("shard " + std::to_string(shard) + " of " + std::to_string(shard_count) +
                    " is given twice");
      }
      for (const auto& fj : j.at("frames")) {
        FrameEvaluation f = frame_from(fj);
        if (f.index >= frames_total || f.index % shard_count != shard ||
            !indices.insert(f.index).second) {
          throw Error("frame " + std::to_string(f.index) +
                      " does not belong to this shard or is repeated");
        }
        frames.push_back(std::move(f));
      }
    } catch (const nlohmann::json::exception& e) {
      throw FileError(path, std::string("not a valid pvn3d eval shard: ") + e.what());
    } catch (const Error& e) {
      throw FileError(path, e.what());
    }
  }
  if (shards_seen.size() != shard_count) {
    std::string missing;
    for (size_t s = 0; s < shard_count; ++s)
      if (!shards_seen.count(s)) missing += (missing.empty() ? "" : ", ") + std::to_string(s);
    throw Error("merge: shard(s) " + missing + " of " + std::to_string(shard_count) + " missing");
  }
  if (indices.size() != frames_total) {
    throw Error("merge: the shards hold " + std::to_string(indices.size()) +
                " frames, the evaluation has " + std::to_string(frames_total));
  }
  MergedEvaluation m;
  try {
    m.options = options_from(identity.at("options"));
    m.info.dataset = identity.at("dataset").get<std::string>();
    m.info.split = identity.at("split").get<std::string>();
    m.info.predictor = identity.at("predictor").get<std::string>();
    for (const auto& [k, v] : identity.at("names").items())
      m.info.names[std::stoi(k)] = v.get<std::string>();
    std::map<int, double> diameters;
    for (const auto& [k, v] : identity.at("diameters_mm").items())
      diameters[std::stoi(k)] = v.get<double>();
    m.report = summarize_frames(std::move(frames), diameters, m.options,
                                identity.at("bop19_missing").get<std::string>());
  } catch (const std::exception& e) {
    throw FileError(first, std::string("not a valid pvn3d eval shard: ") + e.what());
  }
  return m;
}

}  // namespace pvn3d
