// The objects of the synthetic datasets: procedural ones that need nothing installed, and real
// meshes from files (the Stanford bunny and the parasaurolophus that Debian's opencv-doc ships,
// CGAL's sample meshes from libcgal-demo, or any PLY/OFF).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/mesh/mesh.h"
#include "host/synth/texture.h"

namespace pvn3d::synth {

struct RestPose {
  Eigen::Matrix3d R;  // applied to the model before the random yaw about the table normal
  double weight = 1;  // relative probability
  bool spin = false;  // also spin about the model's own z first (a lying cylinder rolls)
};

struct SynthObject {
  std::string name;
  std::string source;  // "procedural" or the mesh file
  Mesh mesh;           // metres, origin at the bbox centre, unit normals, vertex colours
  Texture texture;
  bool symmetric_z = false;  // shape and texture invariant under rotation about z
  // Further rigid transforms (model frame, metres) that leave shape and texture unchanged, as
  // BOP's models_info lists them in `symmetries_discrete` (the identity not included).
  std::vector<Eigen::Matrix4d> symmetries_discrete;
  std::vector<RestPose> rest_poses;
};

// box, can, mug, clamp, clamp_xl: clamp_xl is clamp scaled 1.3x with the identical texture,
// YCB's 051_large_clamp / 052_extra_large_clamp problem.
std::vector<std::string> procedural_object_names();
SynthObject make_procedural_object(const std::string& name);

struct MeshSpec {
  std::string name, path;
  double diameter_m = 0.15;  // the mesh is rescaled to this diameter
};
// "PATH" or "PATH@DIAMETER_MM"; the name is the file's stem.
MeshSpec parse_mesh_spec(const std::string& arg);
// `palette` picks the texture colours, so several meshes differ.
SynthObject make_mesh_object(const MeshSpec& spec, int palette);

// The known meshes that exist on this machine (bunny, parasaurolophus from opencv-doc).
std::vector<MeshSpec> installed_meshes();
// A known mesh by name, or a pvn3d::Error naming the Debian package that ships it.
MeshSpec known_mesh(const std::string& name);

// Objects from a comma-separated list: procedural names, known mesh names, "default" (the five
// procedural objects) and "all" (those plus every installed known mesh), then `extra` meshes.
std::vector<SynthObject> resolve_objects(const std::string& list,
                                         const std::vector<MeshSpec>& extra);

}  // namespace pvn3d::synth
