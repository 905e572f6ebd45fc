// Clutter: random objects that belong to no class (boxes, cylinders, cones, balls, slabs of random
// sizes and textures). They are drawn into a frame, hide what they cover, and appear in no ground
// truth, so a dataset with them shows whether a model reports poses of things it does not know.
#pragma once

#include "host/synth/objects.h"
#include "host/synth/random.h"

namespace pvn3d::synth {

// One random distractor, 2-20 cm across, with its rest poses and a random texture; named
// "distractor" (it is never written as a model).
SynthObject make_distractor(Rng& rng);

}  // namespace pvn3d::synth
