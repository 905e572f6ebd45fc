// One synthetic RGB-D frame from a sampled scene: rasterise the table and the objects, shade the
// visible pixels (procedural albedo, Lambert light, sensor noise), turn the z-buffer into sensor
// depth, and derive BOP's exact masks and per-instance statistics.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "host/io/image_io.h"
#include "host/synth/camera.h"
#include "host/synth/depth_noise.h"
#include "host/synth/objects.h"
#include "host/synth/random.h"
#include "host/synth/scene_sampler.h"

namespace pvn3d::synth {

struct RenderOptions {
  DepthNoiseOptions depth_noise;
  double depth_scale_mm = 0.1;  // one raw depth unit (YCB-V in BOP: 0.1 mm)
  double rgb_noise = 2.0;       // Gaussian sigma in 0..255 units
  bool full_masks = true;       // BOP mask/ (the unoccluded silhouette) too
};

struct InstanceGt {
  int object = 0;  // index into the object list
  Eigen::Matrix3d R_m2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2c = Eigen::Vector3d::Zero();  // metres
  std::array<int, 4> bbox_obj{}, bbox_visib{};      // x, y, w, h; visib [-1]*4 when unseen
  long long px_count_all = 0, px_count_valid = 0, px_count_visib = 0;
  double visib_fract = 0;
};

struct RenderedFrame {
  Image8 rgb;
  Image16 depth;                         // raw units of depth_scale_mm; 0 = no measurement
  std::vector<Image8> mask, mask_visib;  // per instance, 0 or 255 (mask empty without full_masks)
  std::vector<InstanceGt> gt;
};

RenderedFrame render_frame(const std::vector<SynthObject>& objects, const PinholeCamera& camera,
                           const SceneSample& scene, const RenderOptions& options, Rng& rng);

}  // namespace pvn3d::synth
