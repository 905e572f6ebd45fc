#include "host/eval/gt_labels.h"

#include <filesystem>
#include <limits>

#include "host/io/file_error.h"

namespace pvn3d {

std::vector<uint16_t> ground_truth_labels(const bop::Dataset& dataset, const bop::Frame& frame,
                                          int width, int height) {
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<uint16_t> labels(pixels, 0);
  if (frame.gt.empty()) return labels;
  const std::filesystem::path dir = std::filesystem::path(frame.scene_dir) / "mask_visib";
  if (!std::filesystem::is_directory(dir))
    throw FileError(dir.string(), "missing: --gt-masks votes within the instance masks there");
  // The distance of the instance that owns each pixel so far.
  std::vector<double> owner_z(pixels, std::numeric_limits<double>::infinity());
  for (size_t g = 0; g < frame.gt.size(); ++g) {
    const bop::GtInstance& gt = frame.gt[g];
    if (gt.obj_id < 0 || gt.obj_id > std::numeric_limits<uint16_t>::max())
      throw Error(frame.scene_dir + "/scene_gt.json: image " + std::to_string(frame.im_id) +
                  ": obj_id " + std::to_string(gt.obj_id) + " does not fit a 16-bit label");
    const Image8 mask = dataset.load_mask_visib(frame, g);
    if (mask.width != width || mask.height != height)
      throw FileError(frame.mask_visib_path(g),
                      "is " + std::to_string(mask.width) + " x " + std::to_string(mask.height) +
                          ", the frame " + std::to_string(width) + " x " + std::to_string(height));
    const double z = gt.t_m2c_mm.z();
    for (size_t i = 0; i < pixels; ++i) {
      if (mask.data[i] == 0 || !(z < owner_z[i])) continue;
      labels[i] = static_cast<uint16_t>(gt.obj_id);
      owner_z[i] = z;
    }
  }
  return labels;
}

}  // namespace pvn3d
