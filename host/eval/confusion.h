// Class confusions of an evaluation: how often the predictor put another class where an object
// is. A ground-truth instance of class A counts as confused with class B when a prediction of B
// in the same frame lies within `fraction` x diameter(A) of the instance's true centre (its
// translation). This is what mistaking a look-alike (the 1.0x clamp for the 1.3x one) looks like
// in pose terms, whatever the segmentation did.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "host/eval/bop_dataset.h"
#include "host/eval/pose_predictor.h"

namespace pvn3d {

struct FramePredictions;

struct Confusion {
  int gt_obj_id = 0, predicted_obj_id = 0;
  size_t instances = 0;  // ground-truth instances of gt_obj_id in the evaluated frames
  size_t confused = 0;   // of them, with a prediction of predicted_obj_id at their place
  double rate() const { return instances ? 100.0 * confused / instances : 0.0; }
};

// The counts of some frames; tallies of disjoint frame sets add up (shards).
struct ConfusionTally {
  std::map<int, size_t> instances;                 // obj_id -> ground-truth instances
  std::map<std::pair<int, int>, size_t> confused;  // (A, B) -> instances of A confused with B
  void add(const ConfusionTally& other);
  // Every (A, B != A) pair with at least one confusion, ascending (A, B).
  std::vector<Confusion> list() const;
};

ConfusionTally frame_confusions(const bop::Frame& frame, const std::vector<PosePrediction>& poses,
                                const std::map<int, bop::ObjectInfo>& objects,
                                double fraction = 0.25);

// Frames are those of `predictions`; ground truth comes from the dataset.
std::vector<Confusion> count_confusions(const bop::Dataset& dataset,
                                        const std::vector<FramePredictions>& predictions,
                                        double fraction = 0.25);

}  // namespace pvn3d
