// `pvn3d synth`: a whole synthetic BOP dataset, deterministic from the seed. Frame i draws from
// its own random stream (seed, i), so the result does not depend on the number of threads (with
// `sequence`, scene s's layout from the stream (seed, 2^40 + s) and frame i's noise from (seed,
// i)).
//
//   OUT/camera.json, OUT/dataset_info.json (object names, seed, units)
//   OUT/models/models_info.json, obj_000001.ply ...
//   OUT/models_eval/ (the same models evenly resampled, for computing errors, as BOP's)
//   OUT/test_targets_bop19.json, test_targets_bop24.json (for a split not named train*: BOP's
//     localisation targets, instances at least 10 % visible, and detection targets, every image)
//   OUT/SPLIT/000000/scene_camera.json, scene_gt.json, scene_gt_info.json,
//                    rgb/, depth/, mask/, mask_visib/     (frames_per_scene images per scene)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/synth/camera.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "host/synth/scene_sampler.h"
#include "host/synth/sequence.h"

namespace pvn3d::synth {

struct SynthOptions {
  std::string out_dir;
  std::string split = "test";
  int frames = 1000;
  int frames_per_scene = 100;
  uint64_t seed = 0;
  PinholeCamera camera;
  std::vector<SynthObject> objects;
  SceneOptions scene;
  RenderOptions render;
  // Video: each scene folder one continuous shot of one scene (host/synth/sequence.h) instead of
  // an independent scene per frame.
  bool sequence = false;
  SequenceOptions sequence_options;
  int threads = 0;         // 0: std::thread::hardware_concurrency()
  bool overwrite = false;  // remove an existing OUT/SPLIT and OUT/models first
};

struct SynthSummary {
  int frames = 0, scenes = 0;
  size_t instances = 0;
  double seconds = 0;
};

// The BOP19 targets of one image from its scene_gt.json and scene_gt_info.json entries:
// [{im_id, inst_count, obj_id, scene_id}] for every object with an instance whose visib_fract is
// at least bop19::kMinTargetVisibFract, 0.1 (the toolkit's enumerate_test_targets.py).
std::vector<nlohmann::json> test_targets(const nlohmann::json& gt, const nlohmann::json& gt_info,
                                         int scene_id, int im_id);

// `progress(done, total)` is called from the calling thread while frames are made.
SynthSummary generate_dataset(const SynthOptions& options,
                              const std::function<void(size_t, size_t)>& progress = {});

}  // namespace pvn3d::synth
