// The BOP Challenge 2019 pose metrics as the BOP toolkit (github.com/thodan/bop_toolkit,
// scripts/eval_bop19_pose.py) computes them, in its units (millimetres, pixels):
//
//   VSD   visible surface discrepancy (host/eval/vsd.h), delta 15 mm, tau 0.05 .. 0.5 x diameter,
//         correct below theta 0.05 .. 0.5: 100 (tau, theta) pairs;
//   MSSD  max over model points of the 3D distance, min over the object's symmetries, correct
//         below 0.05 .. 0.5 x diameter;
//   MSPD  the same in the image (pixels, scaled by 640 / image width), correct below 5 .. 50 px.
//
// Targets (test_targets_bop19.json, or instances at least 10 % visible): per image and object
// `inst_count`; only that many estimates are scored, the best-scored first (ties in the order the
// estimates are listed), and only the inst_count most visible ground-truth instances can be
// matched. Matching is greedy per image and object, per threshold: each estimate in score order
// takes the unmatched valid instance with the smallest error below the threshold. Recall =
// matched / targets, pooled over all images; AR_X = mean recall over X's thresholds; AR =
// mean(AR_VSD, AR_MSSD, AR_MSPD). Per object: the same over that object's targets.
//
// Everything per image lives in a FrameRecord, so records of disjoint frame sets (shards) merge
// by concatenation and score exactly as one run.
#pragma once

#include <map>
#include <vector>

#include <Eigen/Core>

#include "host/eval/bop_dataset.h"

namespace pvn3d::bop19 {

constexpr double kVsdDeltaMm = 15.0;      // every dataset but ITODD (5)
constexpr double kMaxSymDiscStep = 0.01;  // misc.get_symmetry_transformations
constexpr double kMinTargetVisibFract = 0.1;
constexpr int kMspdReferenceWidth = 640;

// np.arange(0.05, 0.51, 0.05): 0.05 + k 0.05 in doubles (0.15000000000000002, ...), as the
// toolkit passes them on.
std::vector<double> fraction_thresholds();
std::vector<double> vsd_taus();         // = fraction_thresholds()
std::vector<double> mspd_thresholds();  // 5, 10, ..., 50

struct SymmetryTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_mm = Eigen::Vector3d::Zero();
};
// misc.get_symmetry_transformations: the identity and the discrete symmetries, each composed
// with ceil(pi / step) rotations about every continuous axis (identity included).
std::vector<SymmetryTransform> symmetry_transformations(const bop::ObjectInfo& info,
                                                        double max_sym_disc_step = kMaxSymDiscStep);

struct PoseMm {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  // millimetres
};
// pose_error.mssd / mspd over `points` (model frame, mm).
double mssd(const PoseMm& est, const PoseMm& gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<SymmetryTransform>& symmetries);
double mspd(const PoseMm& est, const PoseMm& gt, const Eigen::Matrix3d& K,
            const std::vector<Eigen::Vector3d>& points,
            const std::vector<SymmetryTransform>& symmetries);

// One estimate's errors against one ground-truth instance of its object in the image, as the
// toolkit's errors_*.json hold them (unnormalised: mm, px; +infinity where it skips MSSD).
struct GtErrors {
  int gt_index = 0;         // the instance's index in the image's scene_gt.json list
  std::vector<double> vsd;  // one per tau
  double mssd = 0, mspd = 0;
};

struct Estimate {
  int est_id = 0;  // index among the image's estimates of this object, in the order given
  double score = 0;
  std::vector<GtErrors> errors;  // ascending gt_index: every instance of the object
};

struct Target {
  int obj_id = 0;
  int inst_count = 0;
  std::vector<int> valid_gt;        // the inst_count most visible instances (gt indices)
  std::vector<Estimate> estimates;  // the scored ones, best first
};

struct FrameRecord {
  int scene_id = 0, im_id = 0;
  int width = 0;  // image width, for MSPD's 640 / width
  std::vector<Target> targets;
};

struct ObjectScores {
  int obj_id = 0;
  size_t targets = 0;
  double ar_vsd = 0, ar_mssd = 0, ar_mspd = 0, ar = 0;  // 0..1
};

struct Scores {
  size_t targets = 0, images = 0;
  double ar_vsd = 0, ar_mssd = 0, ar_mspd = 0, ar = 0;  // 0..1, pooled as the toolkit's recall
  std::vector<double> recall_vsd;                       // tau-major: [tau][theta], 100 values
  std::vector<double> recall_mssd;                      // per threshold
  std::vector<double> recall_mspd;
  std::vector<ObjectScores> objects;  // ascending obj_id, objects with targets
};

// `diameters_mm` for every object with a target.
Scores score(const std::vector<FrameRecord>& frames, const std::map<int, double>& diameters_mm);

// (scene, image) -> (obj_id -> inst_count) from test_targets_bop19.json; errors name the file and
// the entry.
using TargetCounts = std::map<std::pair<int, int>, std::map<int, int>>;
TargetCounts read_test_targets(const std::string& path);
// The same from a frame's scene_gt_info (instances with visib_fract >= 0.1); empty without
// gt_info.
std::map<int, int> targets_from_gt_info(const bop::Frame& frame);

}  // namespace pvn3d::bop19
