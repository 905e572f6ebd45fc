// Writes synthetic data in the BOP layout (docs/bop-notes.md), in
// BOP's units: models and translations in millimetres, depth as 16-bit PNG in units of
// `depth_scale` mm (0.1 mm, as YCB-V in BOP), masks as 8-bit PNG (0 / 255).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/synth/camera.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "host/synth/scene_sampler.h"

namespace pvn3d::synth {

// ROOT/models/obj_000001.ply ... (binary PLY, mm, normals, vertex colours), ROOT/models_eval/
// (the same evenly resampled, kEvalSpacingMm between vertices and none repeated: BOP's models for
// computing errors) and models_info.json in both (diameter, min_*, size_*,
// symmetries_continuous for objects symmetric about z, symmetries_discrete). Object i of the
// list is obj_id i + 1.
constexpr double kEvalSpacingMm = 3.0;
void write_models(const std::string& root, const std::vector<SynthObject>& objects);

// DIR/camera.json: fx, fy, cx, cy, width, height, depth_scale.
void write_camera_json(const std::string& path, const PinholeCamera& camera, double depth_scale);

// rgb/IM.png, depth/IM.png, mask/IM_GT.png, mask_visib/IM_GT.png under `scene_dir`, whose
// sub-folders must exist.
void write_frame_images(const std::string& scene_dir, int im_id, const RenderedFrame& frame);

// One image's entries of scene_camera.json, scene_gt.json and scene_gt_info.json.
nlohmann::json scene_camera_entry(const PinholeCamera& camera, const SceneSample& scene,
                                  double depth_scale);
nlohmann::json scene_gt_entry(const RenderedFrame& frame);
nlohmann::json scene_gt_info_entry(const RenderedFrame& frame);

}  // namespace pvn3d::synth
