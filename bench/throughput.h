// pvn3d-bench --throughput: frames per second of the whole estimator when frames overlap, against
// one frame at a time (bench/bench_network.cpp has the per-stage report).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::bench {

// Four runs of `frames` timed frames (after `warmup` untimed ones per estimator), on one device:
//   serial       one estimator, frames_in_flight = 1, estimate() after estimate()
//   in flight 2  one estimator, frames_in_flight = 2: frame N + 1 is submitted before N is
//                waited for
//   2 threads    two estimators sharing the device, one thread each, estimate() after estimate()
//   2 x 2        the same, each with 2 frames in flight
// Prints a table and returns it as JSON ({"device", "runs": [{"mode", "fps", ...}]}).
nlohmann::json run_throughput(const std::string& model_path, const EstimatorOptions& options,
                              int frames, int warmup);

}  // namespace pvn3d::bench
