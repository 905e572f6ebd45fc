#include "host/eval/evaluator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "host/eval/auc.h"
#include "host/mesh/mesh.h"

namespace pvn3d {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Model vertices in metres (BOP models are millimetres).
std::unique_ptr<ModelPoints> load_model_points(const std::string& path) {
  const Mesh mesh = read_mesh(path);
  if (mesh.positions.empty()) throw std::runtime_error(path + ": model has no vertices");
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions)
    pts.push_back(p.cast<double>() / 1000.0);
  return std::make_unique<ModelPoints>(std::move(pts));
}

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

EvalReport evaluate(const bop::Dataset& dataset, PosePredictor& predictor,
                    const EvalOptions& options,
                    const std::function<void(size_t, size_t)>& progress) {
  if (dataset.objects().empty()) {
    throw std::runtime_error(dataset.root() +
                             ": no models_info.json in the model folder: the metrics need the "
                             "object diameters and models");
  }
  std::map<int, double> diameters_m;
  for (const auto& [id, o] : dataset.objects())
    diameters_m[id] = o.diameter_mm / 1000.0;

  std::vector<const bop::Frame*> frames;
  for (const auto& scene : dataset.scenes()) {
    if (!scene.has_gt) {
      throw std::runtime_error(scene.dir +
                               "/scene_gt.json: missing; evaluation needs the ground "
                               "truth");
    }
    if (options.min_visib_fract > 0 && !scene.has_gt_info) {
      throw std::runtime_error(scene.dir + "/scene_gt_info.json: missing; --min-visib needs it");
    }
    for (const auto& f : scene.frames)
      frames.push_back(&f);
  }
  if (options.max_frames > 0 && frames.size() > options.max_frames) {
    frames.resize(options.max_frames);
  }

  std::map<int, std::unique_ptr<ModelPoints>> models;
  auto model = [&](int obj_id, const bop::Frame& f) -> const ModelPoints& {
    auto it = models.find(obj_id);
    if (it != models.end()) return *it->second;
    if (!dataset.objects().count(obj_id)) {
      throw std::runtime_error(f.scene_dir + "/scene_gt.json: image " + std::to_string(f.im_id) +
                               ": obj_id " + std::to_string(obj_id) +
                               " is not in models_info.json");
    }
    return *(models[obj_id] = load_model_points(dataset.model_path(obj_id)));
  };

  std::vector<InstanceResult> results;
  std::vector<FramePredictions> predictions;
  double predictor_seconds = 0;
  for (size_t fi = 0; fi < frames.size(); ++fi) {
    const bop::Frame& f = *frames[fi];
    FrameInput input;
    input.scene_id = f.scene_id;
    input.im_id = f.im_id;
    input.K = f.camera.K;
    if (predictor.needs_images()) {
      input.rgb = dataset.load_rgb(f);
      const auto depth = dataset.load_depth(f);
      if (depth.width != input.rgb.width || depth.height != input.rgb.height) {
        throw std::runtime_error(f.depth_path + ": depth is " + std::to_string(depth.width) + "x" +
                                 std::to_string(depth.height) + ", rgb is " +
                                 std::to_string(input.rgb.width) + "x" +
                                 std::to_string(input.rgb.height));
      }
      input.depth_width = depth.width;
      input.depth_height = depth.height;
      input.depth_m = depth.metres;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<PosePrediction> poses = predictor.predict(input);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& p : poses) {
      if (!p.R.allFinite() || !p.t.allFinite() || !std::isfinite(p.score)) {
        throw std::runtime_error("predictor '" + predictor.name() +
                                 "': non-finite pose for obj_id " + std::to_string(p.obj_id) +
                                 " in scene " + std::to_string(f.scene_id) + " image " +
                                 std::to_string(f.im_id));
      }
    }

    // Ground truth to evaluate, grouped by object id.
    std::map<int, std::vector<size_t>> gt_by_obj;
    for (size_t g = 0; g < f.gt.size(); ++g) {
      if (options.min_visib_fract > 0 && f.gt_info[g].visib_fract < options.min_visib_fract) {
        continue;
      }
      gt_by_obj[f.gt[g].obj_id].push_back(g);
    }
    for (const auto& [obj, gts] : gt_by_obj) {
      const ModelPoints& pts = model(obj, f);
      const bool sym = options.symmetric_obj_ids.count(obj) != 0;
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
          d.add_s = sym ? d.adds : d.add;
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
      }
      results.insert(results.end(), out.begin(), out.end());
    }
    predictions.push_back({f.scene_id, f.im_id, seconds, std::move(poses)});
    predictor_seconds += seconds;
    if (progress) progress(fi + 1, frames.size());
  }

  EvalReport report = summarize(std::move(results), diameters_m, options);
  report.predictions = std::move(predictions);
  report.predictor_seconds = predictor_seconds;
  report.frames = frames.size();
  return report;
}

}  // namespace pvn3d
