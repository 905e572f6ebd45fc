// The tracker's device work for one frame as a graph: `iterations` steps of
// track_normal_equations + track_solve over every slot (gates shrinking geometrically from the
// initial to the final one), then one more normal-equations pass at the final pose and gate whose
// counts give the confidence. Compiled once into a Plan: one command buffer per frame.
//
// Inputs: "depth" (packed u16), "camera" [8], "poses" [slots, 16]. Constants: the model points.
// Outputs: "poses" [slots, 16] (refined), "sums" [slots, 36] (the final pass).
#pragma once

#include <array>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::tracker {

struct TrackGraphOptions {
  int width = 0, height = 0, slots = 0, iterations = 0;
  float initial_gate = 0, gate = 0, depth_edge = 0;
  bool model_normals = false;
};

// Per class: points (object frame, metres) and normals (empty, or one per point).
struct TrackModel {
  std::vector<std::vector<std::array<float, 3>>> points, normals;
};

Graph build_track_graph(const TrackGraphOptions& o, const TrackModel& model);

// The gate of iteration `i` of `iterations` (the last pass uses the final gate).
float track_gate(const TrackGraphOptions& o, int i);

}  // namespace pvn3d::tracker
