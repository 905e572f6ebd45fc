// A small synthetic BOP dataset for the reader and evaluator tests: 3 frames of 96 x 72 in two
// scenes, made by the library (host/synth), so no OpenCV or CLI is needed.
#pragma once

#include <string>

#include "host/synth/generator.h"

namespace pvn3d::test {

inline synth::SynthOptions mini_dataset_options(const std::string& dir) {
  synth::SynthOptions o;
  o.out_dir = dir;
  o.frames = 3;
  o.frames_per_scene = 2;
  o.seed = 7;
  o.camera = synth::ycb_k1_camera(96, 72);
  o.objects = synth::resolve_objects("default", {});
  o.threads = 1;
  return o;
}

inline synth::SynthSummary make_mini_dataset(const std::string& dir) {
  return synth::generate_dataset(mini_dataset_options(dir));
}

}  // namespace pvn3d::test
