// Runs a PosePredictor over a BOP dataset and computes PVN3D's YCB-Video metrics
// (docs/pvn3d-notes.md section 7): per instance ADD, ADD-S and ADD(S) in metres;
// per class and pooled ("ALL", every instance of every class, as PoseCNN) the VOCap AUC over
// [0, 0.1] m of each, ADD-S < 2 cm, and LineMOD's accuracy at 0.1 x diameter; plus the mean of
// the per-class numbers (PVN3D's "average of all objects").
//
// Matching: within a frame and object id, predictions are taken by descending score and each
// takes the still-unmatched ground-truth instance with the smallest ADD(S) (BOP's greedy rule;
// PVN3D predicts one instance per class, where this is a plain assignment). A ground-truth
// instance left without a prediction counts with distance +infinity: in n, below no threshold.
//
// Alongside, the BOP19 metrics (host/eval/bop19.h: VSD, MSSD, MSPD, AR) under the toolkit's own
// rules, when the dataset has what they need (scene_gt_info.json and depth images).
//
// Everything is computed per frame into a FrameEvaluation and summarised afterwards, so the
// frames can be split over independent processes (EvalOptions::shard_*) and their records merged
// (host/eval/eval_shard.h) into exactly the report one process gives.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "host/eval/bop19.h"
#include "host/eval/bop_dataset.h"
#include "host/eval/confusion.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_predictor.h"

namespace pvn3d {

struct EvalOptions {
  std::set<int> symmetric_obj_ids;   // ADD(S) is ADD-S for these
  double auc_max_distance = 0.1;     // metres
  double adds_threshold = 0.02;      // metres (ADD-S < 2 cm)
  double diameter_fraction = 0.1;    // LineMOD's 0.1 d
  double min_visib_fract = 0.0;      // skip ground truth less visible (needs scene_gt_info.json)
  size_t max_frames = 0;             // 0: every frame
  bool bop19 = true;                 // also the BOP19 metrics, where the dataset allows them
  double confusion_fraction = 0.25;  // x diameter (host/eval/confusion.h)
  // The score threshold the confidence report (host/eval/confidence_report.h) states its
  // recall and precision at.
  double confidence_threshold = 0.2;
  // Evaluate only frames k (in dataset order, after max_frames) with k % shard_count ==
  // shard_index.
  size_t shard_index = 0, shard_count = 1;
};

struct InstanceResult {
  int scene_id = 0, im_id = 0, gt_index = 0, obj_id = 0;
  bool matched = false;
  double add = 0, adds = 0, add_s = 0;  // metres; +infinity when not matched
  // BOP's visib_fract of the instance (scene_gt_info.json): the visible share of its surface's
  // projection; NaN when the scene has no scene_gt_info.json.
  double visib_fract = std::numeric_limits<double>::quiet_NaN();
};

struct FramePredictions {
  int scene_id = 0, im_id = 0;
  // Predictor wall time for the frame, or the time a results file gives (negative: unknown).
  double seconds = 0;
  std::vector<PosePrediction> poses;
};

// One frame's share of the evaluation.
struct FrameEvaluation {
  size_t index = 0;  // position in the dataset's frame order (after max_frames)
  FramePredictions predictions;
  std::vector<InstanceResult> instances;
  // Per prediction (in predictions.poses order): the ADD-S of the ground truth it was matched to,
  // metres; +infinity when it matched none (a false positive).
  std::vector<double> pose_adds;
  bop19::FrameRecord bop19;  // no targets when the BOP19 metrics are not computed
  ConfusionTally confusions;
};

struct ClassMetrics {
  int obj_id = 0;  // 0 for the ALL and MEAN rows
  size_t instances = 0;
  double add_auc = 0, adds_auc = 0, add_s_auc = 0;  // 0..100
  double adds_below = 0;                            // % ADD-S < adds_threshold
  double add_d = 0, adds_d = 0, add_s_d = 0;        // % below diameter_fraction x diameter
};

struct EvalReport {
  std::vector<ClassMetrics> classes;  // ascending obj_id, classes with instances only
  ClassMetrics all, mean;
  std::vector<InstanceResult> instances;      // every frame's, in frame order
  std::vector<FramePredictions> predictions;  // in frame order
  std::vector<FrameEvaluation> frame_results;
  bool has_bop19 = false;
  std::string bop19_missing;  // why not, when not
  bop19::Scores bop19;
  std::vector<Confusion> confusions;
  size_t frames = 0;
  double predictor_seconds = 0;  // the known (non-negative) frame times added up
};

// Per-class and pooled metrics from instance distances (exposed for tests).
ClassMetrics class_metrics(int obj_id, const std::vector<const InstanceResult*>& instances,
                           const std::map<int, double>& diameters_m, const EvalOptions& options);
EvalReport summarize(std::vector<InstanceResult> instances,
                     const std::map<int, double>& diameters_m, const EvalOptions& options);

// The whole report from per-frame records (sorted by index here): what evaluate() returns, and
// what merging shards gives. `diameters_mm` for every object with ground truth; `bop19_missing`
// empty when the records hold the BOP19 metrics.
EvalReport summarize_frames(std::vector<FrameEvaluation> frames,
                            const std::map<int, double>& diameters_mm, const EvalOptions& options,
                            const std::string& bop19_missing);

// `progress(done, total)` is called after every frame.
EvalReport evaluate(const bop::Dataset& dataset, PosePredictor& predictor,
                    const EvalOptions& options,
                    const std::function<void(size_t, size_t)>& progress = {});

}  // namespace pvn3d
