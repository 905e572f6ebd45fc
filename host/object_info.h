// What the model file needs to know about one object (docs/model-format.md, `objects` entry),
// computed from its mesh as PVN3D's gen_obj_info.py does (docs/pvn3d-notes.md section 6.5),
// except that the farthest-point sampling starts deterministically:
//   keypoints  8 farthest points over the mesh vertices; the first is the vertex farthest from
//              the bbox centre, each next one maximises the distance to those picked (ties: the
//              lowest vertex index), so the same mesh always gives the same keypoints
//   corners    the axis-aligned bounding box, x slowest, z fastest: (min,min,min), (min,min,max),
//              (min,max,min), ..., (max,max,max)
//   center     the bbox centre (the mean of the corners: the 9th point of the pose fit)
//   radius     half the bbox diagonal
//   diameter   the largest distance between two vertices
// Everything in metres, object frame.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "host/mesh/mesh.h"

namespace pvn3d {

struct ObjectGeometry {
  std::vector<Eigen::Vector3d> keypoints;
  std::array<Eigen::Vector3d, 8> corners;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0, diameter = 0;
};

// Indices of `k` farthest points, starting at `start`; ties go to the lowest index.
std::vector<size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points, size_t k,
                                            size_t start);

// `metres_per_unit` converts the mesh's units (0.001 for a BOP model in millimetres).
// Throws std::invalid_argument when the mesh has fewer than `num_keypoints` vertices.
ObjectGeometry object_geometry(const Mesh& mesh, double metres_per_unit, size_t num_keypoints = 8);

// {"name", "keypoints", "corners", "center", "radius", "diameter", "symmetric"}
nlohmann::json object_entry_json(const ObjectGeometry& g, const std::string& name, bool symmetric);

}  // namespace pvn3d
