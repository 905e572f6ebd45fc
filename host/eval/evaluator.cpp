#include "host/eval/evaluator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "host/eval/auc.h"
#include "host/eval/gt_labels.h"
#include "host/eval/vsd.h"
#include "host/io/file_error.h"
#include "host/mesh/mesh.h"

namespace pvn3d {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Distances {
  double add, adds, add_s;
};

}  // namespace

ClassMetrics class_metrics(int obj_id, const std::vector<const InstanceResult*>& instances,
                           const std::map<int, double>& diameters_m, const EvalOptions& options) {
  ClassMetrics m;
  m.obj_id = obj_id;
  m.instances = instances.size();
  std::vector<double> add, adds, add_s;
  size_t add_d = 0, adds_d = 0, add_s_d = 0;
  for (const InstanceResult* r : instances) {
    add.push_back(r->add);
    adds.push_back(r->adds);
    add_s.push_back(r->add_s);
    auto it = diameters_m.find(r->obj_id);
    if (it == diameters_m.end()) {
      throw std::invalid_argument("class_metrics: no diameter for object " +
                                  std::to_string(r->obj_id));
    }
    const double thr = options.diameter_fraction * it->second;
    add_d += r->add < thr;
    adds_d += r->adds < thr;
    add_s_d += r->add_s < thr;
  }
  m.add_auc = vocap_auc(add, options.auc_max_distance);
  m.adds_auc = vocap_auc(adds, options.auc_max_distance);
  m.add_s_auc = vocap_auc(add_s, options.auc_max_distance);
  m.adds_below = percent_below(adds, options.adds_threshold);
  if (!instances.empty()) {
    const double n = static_cast<double>(instances.size());
    m.add_d = 100.0 * add_d / n;
    m.adds_d = 100.0 * adds_d / n;
    m.add_s_d = 100.0 * add_s_d / n;
  }
  return m;
}

EvalReport summarize(std::vector<InstanceResult> instances,
                     const std::map<int, double>& diameters_m, const EvalOptions& options) {
  EvalReport report;
  report.instances = std::move(instances);
  std::map<int, std::vector<const InstanceResult*>> by_class;
  std::vector<const InstanceResult*> all;
  for (const auto& r : report.instances) {
    by_class[r.obj_id].push_back(&r);
    all.push_back(&r);
  }
  for (const auto& [id, list] : by_class)
    report.classes.push_back(class_metrics(id, list, diameters_m, options));
  report.all = class_metrics(0, all, diameters_m, options);
  report.mean.instances = report.all.instances;
  if (!report.classes.empty()) {
    const double k = static_cast<double>(report.classes.size());
    for (const auto& c : report.classes) {
      report.mean.add_auc += c.add_auc / k;
      report.mean.adds_auc += c.adds_auc / k;
      report.mean.add_s_auc += c.add_s_auc / k;
      report.mean.adds_below += c.adds_below / k;
      report.mean.add_d += c.add_d / k;
      report.mean.adds_d += c.adds_d / k;
      report.mean.add_s_d += c.add_s_d / k;
    }
  }
  return report;
}

EvalReport summarize_frames(std::vector<FrameEvaluation> frames,
                            const std::map<int, double>& diameters_mm, const EvalOptions& options,
                            const std::string& bop19_missing) {
  std::sort(frames.begin(), frames.end(),
            [](const FrameEvaluation& a, const FrameEvaluation& b) { return a.index < b.index; });
  std::map<int, double> diameters_m;
  for (const auto& [id, d] : diameters_mm)
    diameters_m[id] = d / 1000.0;
  std::vector<InstanceResult> instances;
  std::vector<FramePredictions> predictions;
  std::vector<bop19::FrameRecord> records;
  ConfusionTally confusions;
  double seconds = 0;
  for (const FrameEvaluation& f : frames) {
    instances.insert(instances.end(), f.instances.begin(), f.instances.end());
    predictions.push_back(f.predictions);
    records.push_back(f.bop19);
    confusions.add(f.confusions);
    if (f.predictions.seconds > 0) seconds += f.predictions.seconds;
  }
  EvalReport report = summarize(std::move(instances), diameters_m, options);
  report.predictions = std::move(predictions);
  report.frames = frames.size();
  report.predictor_seconds = seconds;
  report.confusions = confusions.list();
  report.bop19_missing = bop19_missing;
  report.has_bop19 = bop19_missing.empty();
  if (report.has_bop19) report.bop19 = bop19::score(records, diameters_mm);
  report.frame_results = std::move(frames);
  return report;
}

namespace {

// A model as both metrics read it: vertices in metres for ADD / ADD-S, in millimetres for MSSD
// and MSPD, and the mesh for VSD.
struct EvalModel {
  std::unique_ptr<ModelPoints> points_m;
  std::vector<Eigen::Vector3d> points_mm;
  std::unique_ptr<bop19::VsdRenderer> renderer;
  std::vector<bop19::SymmetryTransform> symmetries;
};

// Each object's model, read once on first use: points for ADD / ADD-S and MSSD / MSPD, and the
// VSD renderer when the BOP19 metrics are computed.
class EvalModels {
 public:
  EvalModels(const bop::Dataset& dataset, bool with_renderer)
      : dataset_(dataset), with_renderer_(with_renderer) {}

  EvalModel& operator()(int obj_id) {
    auto it = models_.find(obj_id);
    if (it != models_.end()) return it->second;
    const std::string path = dataset_.model_path(obj_id);
    Mesh mesh = read_mesh(path);
    if (mesh.positions.empty()) throw FileError(path, "model has no vertices");
    EvalModel m;
    std::vector<Eigen::Vector3d> pts;
    for (const auto& p : mesh.positions) {
      m.points_mm.push_back(p.cast<double>());
      pts.push_back(p.cast<double>() / 1000.0);
    }
    m.points_m = std::make_unique<ModelPoints>(std::move(pts));
    m.symmetries = bop19::symmetry_transformations(dataset_.objects().at(obj_id));
    if (with_renderer_) m.renderer = std::make_unique<bop19::VsdRenderer>(std::move(mesh));
    return models_.emplace(obj_id, std::move(m)).first->second;
  }

 private:
  const bop::Dataset& dataset_;
  bool with_renderer_;
  std::map<int, EvalModel> models_;
};

// Why the BOP19 metrics cannot be computed for these frames, or "".
std::string bop19_blocker(const bop::Dataset& dataset,
                          const std::vector<const bop::Frame*>& frames) {
  for (const auto& scene : dataset.scenes()) {
    if (!scene.has_gt_info) return scene.dir + "/scene_gt_info.json is missing (visib_fract)";
  }
  for (const bop::Frame* f : frames) {
    if (f->depth_path.empty()) {
      return f->scene_dir + ": no depth/ image for image " + std::to_string(f->im_id) +
             " (VSD needs it)";
    }
  }
  return "";
}

// The BOP19 record of one frame (eval_calc_errors.py with n_top = -1, then the validity rule
// of eval_calc_scores.py with visib_gt_min = -1).
bop19::FrameRecord bop19_frame(const bop::Dataset& dataset, const bop::Frame& f,
                               const std::map<int, int>& targets,
                               const std::vector<PosePrediction>& poses, EvalModels& model) {
  bop19::FrameRecord rec;
  rec.scene_id = f.scene_id;
  rec.im_id = f.im_id;
  if (targets.empty()) return rec;
  const Image16 raw = dataset.load_depth_raw(f);
  rec.width = raw.width;
  const bop19::DepthMm depth =
      bop19::depth_mm_from_raw(raw.width, raw.height, raw.data, f.camera.depth_scale);
  const Eigen::Matrix3d& K = f.camera.K;
  const std::vector<double> taus = bop19::vsd_taus();

  // The most visible instances first (a stable sort, as Python's sorted()).
  std::vector<int> by_visibility(f.gt.size());
  std::iota(by_visibility.begin(), by_visibility.end(), 0);
  std::stable_sort(by_visibility.begin(), by_visibility.end(), [&](int a, int b) {
    return f.gt_info[a].visib_fract > f.gt_info[b].visib_fract;
  });
  std::map<int, std::vector<float>> gt_depth;  // rendered once per instance
  for (const auto& [obj, count] : targets) {
    bop19::Target t;
    t.obj_id = obj;
    t.inst_count = count;
    int to_add = count;
    for (int g : by_visibility)
      if (f.gt[g].obj_id == obj && to_add > 0) t.valid_gt.push_back(g), --to_add;
    std::sort(t.valid_gt.begin(), t.valid_gt.end());
    std::vector<std::pair<int, const PosePrediction*>> ests;  // (est_id, pose)
    for (const PosePrediction& p : poses)
      if (p.obj_id == obj) ests.emplace_back(static_cast<int>(ests.size()), &p);
    std::stable_sort(ests.begin(), ests.end(), [](const auto& a, const auto& b) {
      return a.second->score > b.second->score;
    });
    if (ests.size() > static_cast<size_t>(count)) ests.resize(static_cast<size_t>(count));
    if (ests.empty()) {
      rec.targets.push_back(std::move(t));
      continue;
    }
    EvalModel& m = model(obj);
    const double diameter = dataset.objects().at(obj).diameter_mm;
    for (const auto& [est_id, p] : ests) {
      bop19::Estimate e;
      e.est_id = est_id;
      e.score = p->score;
      const bop19::PoseMm est{p->R, p->t * 1000.0};
      std::vector<float> est_depth;
      for (size_t g = 0; g < f.gt.size(); ++g) {
        if (f.gt[g].obj_id != obj) continue;
        const bop19::PoseMm gt{f.gt[g].R_m2c, f.gt[g].t_m2c_mm};
        bop19::GtErrors ge;
        ge.gt_index = static_cast<int>(g);
        if (!bop19::sphere_projections_overlap(0.5 * diameter, est.t, gt.t)) {
          ge.vsd.assign(taus.size(), 1.0);
        } else {
          if (est_depth.empty()) est_depth = m.renderer->render(est, K, depth.width, depth.height);
          auto it = gt_depth.find(static_cast<int>(g));
          if (it == gt_depth.end())
            it = gt_depth
                     .emplace(static_cast<int>(g),
                              m.renderer->render(gt, K, depth.width, depth.height))
                     .first;
          ge.vsd = bop19::vsd(depth, est_depth, it->second, K, bop19::kVsdDeltaMm, taus, diameter);
        }
        ge.mssd = (est.t - gt.t).norm() < diameter ? bop19::mssd(est, gt, m.points_mm, m.symmetries)
                                                   : std::numeric_limits<double>::infinity();
        ge.mspd = bop19::mspd(est, gt, K, m.points_mm, m.symmetries);
        e.errors.push_back(std::move(ge));
      }
      t.estimates.push_back(std::move(e));
    }
    rec.targets.push_back(std::move(t));
  }
  return rec;
}

}  // namespace

namespace {

// The frames this shard evaluates, in the dataset's order (after --max-frames), with their index
// among all frames; checks that every scene has what the options need.
std::vector<std::pair<size_t, const bop::Frame*>> frames_of_shard(
    const bop::Dataset& dataset, const EvalOptions& options, std::vector<const bop::Frame*>& all) {
  for (const auto& scene : dataset.scenes()) {
    if (!scene.has_gt) {
      throw FileError(scene.dir + "/scene_gt.json", "missing; evaluation needs the ground truth");
    }
    if (options.min_visib_fract > 0 && !scene.has_gt_info) {
      throw FileError(scene.dir + "/scene_gt_info.json", "missing; --min-visib needs it");
    }
    for (const auto& f : scene.frames)
      all.push_back(&f);
  }
  if (options.max_frames > 0 && all.size() > options.max_frames) all.resize(options.max_frames);
  std::vector<std::pair<size_t, const bop::Frame*>> mine;
  for (size_t k = options.shard_index; k < all.size(); k += options.shard_count)
    mine.emplace_back(k, all[k]);
  return mine;
}

// A ground-truth object id must be one models_info.json describes.
void check_known_object(const bop::Dataset& dataset, int obj_id, const bop::Frame& f) {
  if (!dataset.objects().count(obj_id)) {
    throw FileError(f.scene_dir + "/scene_gt.json", "image " + std::to_string(f.im_id) +
                                                        ": obj_id " + std::to_string(obj_id) +
                                                        " is not in models_info.json");
  }
}

// What the predictor sees of a frame: the images only when it reads them (a predictions file
// does not).
FrameInput frame_input(const bop::Dataset& dataset, const bop::Frame& f, bool with_images,
                       bool with_labels) {
  FrameInput input;
  input.scene_id = f.scene_id;
  input.im_id = f.im_id;
  input.K = f.camera.K;
  if (!with_images) return input;
  input.rgb = dataset.load_rgb(f);
  const auto depth = dataset.load_depth(f);
  if (depth.width != input.rgb.width || depth.height != input.rgb.height) {
    throw FileError(f.depth_path, "depth is " + std::to_string(depth.width) + "x" +
                                      std::to_string(depth.height) + ", rgb is " +
                                      std::to_string(input.rgb.width) + "x" +
                                      std::to_string(input.rgb.height));
  }
  input.depth_width = depth.width;
  input.depth_height = depth.height;
  input.depth_m = depth.metres;
  if (with_labels) input.labels = ground_truth_labels(dataset, f, depth.width, depth.height);
  return input;
}

void check_finite_poses(const PosePredictor& predictor, const bop::Frame& f,
                        const std::vector<PosePrediction>& poses) {
  for (const auto& p : poses) {
    if (!p.R.allFinite() || !p.t.allFinite() || !std::isfinite(p.score)) {
      throw Error("predictor '" + predictor.name() + "': non-finite pose for obj_id " +
                  std::to_string(p.obj_id) + " in scene " + std::to_string(f.scene_id) + " image " +
                  std::to_string(f.im_id));
    }
  }
}

// One object's ground-truth instances `gts` of frame f matched to its predictions: greedily, the
// highest score first, each prediction to the nearest unmatched instance by ADD(-S); instances
// left unmatched keep infinite distances. A matched prediction's ADD-S goes to its entry of
// pose_adds (one per prediction of the frame), for the confidence report.
std::vector<InstanceResult> match_object(const bop::Frame& f, int obj,
                                         const std::vector<size_t>& gts,
                                         const std::vector<PosePrediction>& poses,
                                         const ModelPoints& pts, bool symmetric,
                                         std::vector<double>& pose_adds) {
  std::vector<const PosePrediction*> preds;
  for (const auto& p : poses)
    if (p.obj_id == obj) preds.push_back(&p);
  std::stable_sort(
      preds.begin(), preds.end(),
      [](const PosePrediction* a, const PosePrediction* b) { return a->score > b->score; });
  std::vector<bool> taken(gts.size(), false);
  std::vector<InstanceResult> out(gts.size());
  for (size_t k = 0; k < gts.size(); ++k) {
    out[k] = {f.scene_id, f.im_id, static_cast<int>(gts[k]), obj, false, kInf, kInf, kInf};
  }
  for (const PosePrediction* p : preds) {
    size_t best = gts.size();
    Distances best_d{kInf, kInf, kInf};
    for (size_t k = 0; k < gts.size(); ++k) {
      if (taken[k]) continue;
      const auto& g = f.gt[gts[k]];
      const Pose gt_pose{g.R_m2c, g.t_m2c_mm / 1000.0};
      const Pose est{p->R, p->t};
      Distances d;
      d.add = add_distance(pts, gt_pose, est);
      d.adds = adds_distance(pts, gt_pose, est);
      d.add_s = symmetric ? d.adds : d.add;
      if (best == gts.size() || d.add_s < best_d.add_s) {
        best = k;
        best_d = d;
      }
    }
    if (best == gts.size()) break;  // every ground truth of this object is matched
    taken[best] = true;
    out[best].matched = true;
    out[best].add = best_d.add;
    out[best].adds = best_d.adds;
    out[best].add_s = best_d.add_s;
    pose_adds[static_cast<size_t>(p - poses.data())] = best_d.adds;
  }
  return out;
}

// The ADD / ADD-S results of every evaluated ground-truth instance of frame f (those visible
// enough for --min-visib), grouped by object; pose_adds as in match_object.
std::vector<InstanceResult> frame_instances(const bop::Dataset& dataset, const bop::Frame& f,
                                            const std::vector<PosePrediction>& poses,
                                            const EvalOptions& options, EvalModels& models,
                                            std::vector<double>& pose_adds) {
  std::map<int, std::vector<size_t>> gt_by_obj;
  for (size_t g = 0; g < f.gt.size(); ++g) {
    if (options.min_visib_fract > 0 && f.gt_info[g].visib_fract < options.min_visib_fract) {
      continue;
    }
    gt_by_obj[f.gt[g].obj_id].push_back(g);
  }
  std::vector<InstanceResult> instances;
  for (const auto& [obj, gts] : gt_by_obj) {
    check_known_object(dataset, obj, f);
    const bool symmetric = options.symmetric_obj_ids.count(obj) != 0;
    auto out = match_object(f, obj, gts, poses, *models(obj).points_m, symmetric, pose_adds);
    if (f.gt_info.size() == f.gt.size())
      for (InstanceResult& r : out)
        r.visib_fract = f.gt_info[static_cast<size_t>(r.gt_index)].visib_fract;
    instances.insert(instances.end(), out.begin(), out.end());
  }
  return instances;
}

}  // namespace

EvalReport evaluate(const bop::Dataset& dataset, PosePredictor& predictor,
                    const EvalOptions& options,
                    const std::function<void(size_t, size_t)>& progress) {
  if (dataset.objects().empty()) {
    throw FileError(dataset.root(),
                    "no models_info.json in the model folder: the metrics need the object "
                    "diameters and models");
  }
  if (options.shard_count < 1 || options.shard_index >= options.shard_count) {
    throw std::invalid_argument("evaluate: shard " + std::to_string(options.shard_index) + " of " +
                                std::to_string(options.shard_count) + " does not exist");
  }
  std::map<int, double> diameters_mm;
  for (const auto& [id, o] : dataset.objects())
    diameters_mm[id] = o.diameter_mm;

  std::vector<const bop::Frame*> frames;
  const auto mine = frames_of_shard(dataset, options, frames);

  std::string bop19_missing = options.bop19 ? bop19_blocker(dataset, frames) : "not requested";
  bop19::TargetCounts target_file;
  const std::string targets_path =
      (std::filesystem::path(dataset.root()) / "test_targets_bop19.json").string();
  const bool have_target_file = bop19_missing.empty() && std::filesystem::exists(targets_path);
  if (have_target_file) target_file = bop19::read_test_targets(targets_path);

  EvalModels models(dataset, bop19_missing.empty());

  std::vector<FrameEvaluation> results;
  for (size_t done = 0; done < mine.size(); ++done) {
    const auto& [index, frame] = mine[done];
    const bop::Frame& f = *frame;
    const FrameInput input =
        frame_input(dataset, f, predictor.needs_images(), predictor.needs_gt_labels());
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<PosePrediction> poses = predictor.predict(input);
    const double measured =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::optional<double> reported = predictor.frame_seconds(f.scene_id, f.im_id);
    check_finite_poses(predictor, f, poses);

    FrameEvaluation fe;
    fe.index = index;
    fe.pose_adds.assign(poses.size(), kInf);
    fe.instances = frame_instances(dataset, f, poses, options, models, fe.pose_adds);
    if (bop19_missing.empty()) {
      std::map<int, int> targets;
      if (have_target_file) {
        const auto it = target_file.find({f.scene_id, f.im_id});
        if (it != target_file.end()) targets = it->second;
      } else {
        targets = bop19::targets_from_gt_info(f);
      }
      for (const auto& [obj, n] : targets)
        check_known_object(dataset, obj, f);
      fe.bop19 = bop19_frame(dataset, f, targets, poses, models);
    }
    fe.confusions = frame_confusions(f, poses, dataset.objects(), options.confusion_fraction);
    fe.predictions = {f.scene_id, f.im_id, reported ? *reported : measured, std::move(poses)};
    results.push_back(std::move(fe));
    if (progress) progress(done + 1, mine.size());
  }
  return summarize_frames(std::move(results), diameters_mm, options, bop19_missing);
}

}  // namespace pvn3d
