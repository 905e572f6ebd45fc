// `pvn3d eval --predictions results.csv`: any method's BOP19 results file as a PosePredictor, so
// it is scored with the same tables as the PVN3D estimator.
//
// The file (inout.load_bop_results): an optional header line
// `scene_id,im_id,obj_id,score,R,t,time`, then one estimate per line with exactly 7 comma-separated
// fields; R is 9 numbers row-major, t 3 numbers in millimetres, time the seconds for the whole
// image (the same on every line of an image, within 1 ms, as the toolkit checks; negative for
// unknown). Every problem is an error naming the file and the line: a missing field, a number that
// does not parse or is not finite, R not a rotation (|R^T R - I| > 1e-2, lenient to rounding), an
// image or object the dataset does not have, times that disagree within an image.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "host/eval/pose_predictor.h"

namespace pvn3d {

struct CsvImage {
  double seconds = -1;
  std::vector<PosePrediction> poses;  // in file order; t in metres
};

// (scene_id, im_id) -> the image's estimates. Checked against `dataset` when given.
std::map<std::pair<int, int>, CsvImage> read_bop_results(const std::string& path,
                                                         const bop::Dataset* dataset);

class CsvPredictor final : public PosePredictor {
 public:
  CsvPredictor(const std::string& path, const bop::Dataset& dataset);
  std::string name() const override { return name_; }
  bool needs_images() const override { return false; }
  std::vector<PosePrediction> predict(const FrameInput& frame) override;
  // The file's time for the image, -1 for an image it has no line for.
  std::optional<double> frame_seconds(int scene_id, int im_id) const override;

 private:
  std::string name_;
  std::map<std::pair<int, int>, CsvImage> images_;
};

}  // namespace pvn3d
