// Video sequences for `pvn3d synth --sequence`: every scene folder is one continuous shot of one
// sampled scene (host/synth/scene_sampler.h). Frame f of a scene moves the camera smoothly around
// the scene's look-at point (a steady orbit in azimuth, elevation and distance oscillating
// gently), optionally slides and turns one object back and forth on the table, and optionally
// sweeps an occluder (a board that is no object of the dataset) in front of one object: it slides
// in over `occlusion_ramp` frames, hides the object completely for `occlusion_frames` frames and
// slides out again, starting at frame `occlusion_start`. All motions are smooth functions of the
// frame index, so the frames of a scene can be rendered in any order, by any thread.
#pragma once

#include <vector>

#include "host/synth/camera.h"
#include "host/synth/objects.h"
#include "host/synth/scene_sampler.h"

namespace pvn3d::synth {

struct SequenceOptions {
  double orbit_deg_per_frame = 0.5;  // azimuth
  double elevation_swing_deg = 6;    // amplitude of the elevation's oscillation
  double distance_swing = 0.05;      // metres, amplitude of the distance's oscillation
  int swing_period = 90;             // frames
  bool moving_object = false;        // the first placed object slides and turns
  double object_travel = 0.06;       // metres, amplitude of its slide
  double object_turn_deg = 20;       // amplitude of its turn about the table's normal
  int occlusion_frames = 10;         // 0: no occluder
  int occlusion_start = 20;          // frame the occluder starts to slide in
  int occlusion_ramp = 6;            // frames to slide in (and out)
};

// The scene of frame `frame` of a sequence whose first frame is `base`. The occluder hides
// `base.objects[0]`, the object that moves when moving_object is set.
SceneSample sequence_frame(const SceneSample& base, const std::vector<SynthObject>& objects,
                           const SequenceOptions& options, int frame);

// Whether the occluder hides the object completely in `frame` (the hold between the ramps).
bool sequence_fully_occluded(const SequenceOptions& options, int frame);

}  // namespace pvn3d::synth
