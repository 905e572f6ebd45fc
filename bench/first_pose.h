// pvn3d-bench --first-pose: the time from nothing to the first pose (the estimator's construction
// and its first frame), with every cache cold and with every cache warm, with and without the
// warm-up frame (EstimatorOptions::warm_up).
//
// Caches live across processes, so each start is a child process of this one (the same binary,
// run with --first-pose-child), with Mesa's shader cache (MESA_SHADER_CACHE_DIR) and the
// pipeline cache file (PVN3D_PIPELINE_CACHE_DIR, docs/developing.md "Pipeline cache") in folders
// of its own: empty for the cold start, as the cold start left them for the warm one.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::bench {

// The four starts (cold and warm, warm-up on and off) of `model_path` with `options`, each a
// child `self` --first-pose-child; prints a table and returns it as JSON
// ({"device", "driver", "starts": [{"caches", "warm_up", "construction_ms", ...}]}).
nlohmann::json run_first_pose(const std::string& self, const std::string& model_path,
                              const EstimatorOptions& options, int later_frames);

// One start in this process: opens the device and constructs the estimator on it, runs the first
// frame, then `later_frames` more, then constructs a second estimator of the model on the same
// device without warm-up and runs its first frame; prints one line of JSON (construction_ms,
// warm_up_ms, first_frame_ms, later_frame_ms (their median), second_construction_ms,
// second_first_frame_ms, device, driver) on stdout.
int first_pose_child(const std::string& model_path, const EstimatorOptions& options,
                     int later_frames);

}  // namespace pvn3d::bench
