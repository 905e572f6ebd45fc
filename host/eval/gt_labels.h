// `pvn3d eval --gt-masks`: a frame's ground-truth instance masks (BOP's mask_visib/IMAGE_GT.png,
// the visible part of each instance) as the class image the estimator votes within
// (EstimatorOptions::labels_from_frame): each mask's pixels get its instance's obj_id (the model's
// class c is the dataset's object id c). Visible masks should not overlap; where they do (a
// dataset's rounding at edges), the instance nearer the camera (smaller t_z) wins, as it would
// hide the other.
#pragma once

#include <cstdint>
#include <vector>

#include "host/eval/bop_dataset.h"

namespace pvn3d {

// width x height class ids, 0 where no mask covers the pixel. Throws FileError naming the folder
// when the frame has ground truth but its scene has no mask_visib/ folder, naming the file when a
// mask is missing, unreadable or of another size; pvn3d::Error for an obj_id above 65535.
std::vector<uint16_t> ground_truth_labels(const bop::Dataset& dataset, const bop::Frame& frame,
                                          int width, int height);

}  // namespace pvn3d
