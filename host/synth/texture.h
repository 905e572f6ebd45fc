// Procedural textures: a colour for every point of an object's surface, evaluated in the object
// frame (metres) so the pattern moves with the object. No UV maps are needed; the rasteriser
// shades each pixel from its interpolated object-frame position, and the PLY models carry the
// same function sampled at the vertices.
#pragma once

#include <Eigen/Core>

namespace pvn3d::synth {

enum class Pattern {
  kStripes,   // bands across `axis`
  kCheckers,  // a 3D checkerboard
  kNoise,     // smooth value noise (3 octaves) blending the two colours
  kWood,      // stripes across `axis` warped by noise
};

struct Texture {
  Pattern pattern = Pattern::kNoise;
  Eigen::Vector3f a = {0.5f, 0.5f, 0.5f}, b = {0.2f, 0.2f, 0.2f};  // linear 0..1 colours
  float period = 0.02f;                                            // metres
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();
  float grain = 0.f;  // 0..1: value-noise speckle mixed into any pattern
  float scale = 1.f;  // the object's scale: p is divided by it, so a scaled
                      // copy of an object carries the identical pattern
  unsigned seed = 0;  // picks the noise lattice
};

// The albedo at object-frame point p.
Eigen::Vector3f albedo(const Texture& texture, const Eigen::Vector3f& p);

// The linear RGB colour of hue h (0..1, wrapping), saturation s and value v.
Eigen::Vector3f hsv_colour(double h, double s, double v);

// Smooth value noise in [0, 1) at p (lattice spacing 1), from `seed`.
float value_noise(const Eigen::Vector3f& p, unsigned seed);

}  // namespace pvn3d::synth
