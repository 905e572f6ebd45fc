// The tracker's model points from a folder of BOP meshes (DIR/obj_000001.ply, ... in millimetres,
// class c from obj_{c}): each mesh's vertices, every k-th so that at most `max_points` remain, in
// metres, with the mesh's vertex normals (computed from its faces when the file has none; a mesh
// with a vertex in no face gets no normals, and the tracker then uses all its points).
#pragma once

#include <string>

#include "pvn3d/tracker.h"

namespace pvn3d::tracker {

// Fills options.model_points (and, with `with_normals`, model_normals) for classes 1..classes-1
// whose mesh exists.
// Throws FileError naming `dir` when it is not a folder or holds none of the meshes, and the
// mesh file when it cannot be read.
void load_model_points(const std::string& dir, int classes, TrackerOptions& options,
                       bool with_normals, size_t max_points = 2000);

}  // namespace pvn3d::tracker
