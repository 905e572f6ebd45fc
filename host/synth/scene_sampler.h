// Random scenes: a camera looking down at a textured table from 0.5-1.2 m, and objects resting
// on it in random upright or lying poses, close enough together to occlude each other; optionally
// several instances of a class and clutter of no class. With the defaults (one copy, no clutter)
// a seed draws exactly the scenes it drew before those options existed.
// World frame: the table is the plane z = 0, z up.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "host/synth/camera.h"
#include "host/synth/objects.h"
#include "host/synth/random.h"
#include "host/synth/texture.h"

namespace pvn3d::synth {

struct SceneOptions {
  // Distinct classes per scene, clamped to the number of objects; 0 gives scenes without any.
  int min_objects = 3, max_objects = 6;
  int max_copies = 1;  // instances of each chosen class: 1..max_copies, uniformly
  int min_distractors = 0, max_distractors = 0;   // clutter of no class (distractors.h)
  double min_distance = 0.5, max_distance = 1.2;  // camera to the look-at point, metres
  double min_elevation_deg = 30, max_elevation_deg = 80;
  double gap = 0.003;            // metres between the footprint rectangles of two objects
  double cluster_spread = 0.03;  // metres: how far beyond its neighbour an object may be placed
};

struct PlacedObject {
  int object = 0;  // index into the object list
  Eigen::Matrix3d R_m2w = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2w = Eigen::Vector3d::Zero();
};

// Something in the scene that is no object of the dataset (no ground truth, no model): it only
// hides what is behind it, as a hand or a passer-by does (the video sequences' occluder).
struct SceneOccluder {
  Mesh mesh;  // metres
  Texture texture;
  Eigen::Matrix3d R_m2w = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2w = Eigen::Vector3d::Zero();
};

struct SceneSample {
  Eigen::Matrix3d R_w2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_w2c = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();
  std::vector<PlacedObject> objects;
  // Clutter: `distractors[i].object` indexes `distractor_objects`, which only this scene uses.
  std::vector<SynthObject> distractor_objects;
  std::vector<PlacedObject> distractors;
  Texture table;
  Eigen::Vector3d light_w = Eigen::Vector3d::UnitZ();  // towards the light
  double ambient = 0.4, diffuse = 0.6;
  std::vector<SceneOccluder> occluders;  // drawn after the objects
};

SceneSample sample_scene(const std::vector<SynthObject>& objects, const PinholeCamera& camera,
                         const SceneOptions& options, Rng& rng);

// World -> camera for a camera at `eye` looking at `target` with the world z axis up in the image.
void look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, Eigen::Matrix3d& R_w2c,
             Eigen::Vector3d& t_w2c);

}  // namespace pvn3d::synth
