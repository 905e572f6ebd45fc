// Sensor-like depth from the exact z-buffer, after structured-light/ToF sensors (Kinect-class):
//  - axial Gaussian noise sigma(z) = sigma_base + sigma_quad (z - z_ref)^2, metres: the model of
//    Nguyen, Izadi and Lovell (3DIMPVT 2012) for the Kinect, growing with z^2;
//  - holes at depth edges (a 3x3 neighbour more than max(edge_jump, 3% z) away or empty), each
//    dropped with probability edge_drop, as sensors lose returns at discontinuities;
//  - holes at grazing angles: dropped with a probability rising linearly from 0 at
//    grazing_start_deg to 1 at grazing_end_deg between the surface normal and the ray;
//  - random dropouts.
#pragma once

#include <vector>

#include "host/synth/random.h"

namespace pvn3d::synth {

struct DepthNoiseOptions {
  bool enabled = true;
  double sigma_base = 0.0012, sigma_quad = 0.0019, z_ref = 0.4;
  double edge_jump = 0.01, edge_drop = 0.6;
  double grazing_start_deg = 72, grazing_end_deg = 86;
  double dropout = 0.002;
};

// `z` is the clean depth in metres (+infinity: nothing), `cos_incidence` |cos| of the angle between
// the surface normal and the viewing ray per pixel. Returns metres, 0 for a hole.
std::vector<float> sensor_depth(const std::vector<float>& z,
                                const std::vector<float>& cos_incidence, int width, int height,
                                const DepthNoiseOptions& options, Rng& rng);

}  // namespace pvn3d::synth
