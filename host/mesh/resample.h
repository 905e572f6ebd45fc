// Even resampling of a triangle mesh, for the evaluation models BOP calls models_eval: the mean
// and max of a pose error over a model's vertices (ADD, ADD-S, MSSD, MSPD) weight every part of
// the surface by its vertex density, so the vertices should cover the surface evenly and none
// should be repeated (a modelling mesh repeats every vertex on a crease, once per face, and crowds
// them at poles and small details). The BOP toolkit makes its models_eval with MeshLab (a voxel
// remesh, then quadric decimation); this is a simpler surface-based way to the same property:
//
//   1. weld: vertices closer than 1e-3 x spacing become one, and an edge with another vertex on it
//      (a T-junction) is split there, so that faces meeting along an edge share it;
//   2. refine: split every edge longer than spacing / 2 until none is;
//   3. seed: a greedy Poisson-disk sample of the refined vertices, no two seeds of one connected
//      part closer than `spacing` unless their normals differ by more than 120 degrees (the two
//      sides of a wall thinner than the spacing, or two faces of a sharp edge, keep their own);
//   4. cluster: every refined vertex joins the seed nearest along the surface (multi-source
//      Dijkstra over the mesh edges, so a thin wall's two sides stay apart);
//   5. the seeds are the new vertices (each an exact point of the input surface) and every
//      refined triangle whose three corners fall into three different clusters is a new face.
//
// An open boundary of the input (a hole, the rim of an open tube) recedes by up to half the
// spacing, since faces join the seeds around it. The result keeps the input's winding, gets
// area-weighted vertex normals and, when the input has them, vertex colours (linearly interpolated
// along split edges).
#pragma once

#include "host/mesh/mesh.h"

namespace pvn3d {

// Merges vertices closer than `tolerance` (the first one's attributes are kept), drops triangles
// that become degenerate and exact duplicates of another triangle.
Mesh weld_vertices(const Mesh& mesh, float tolerance);

// The steps above; `spacing` in the mesh's units (> 0). Throws std::invalid_argument for an empty
// mesh or a spacing so small that the refined mesh would exceed 20 million vertices.
Mesh resample_evenly(const Mesh& mesh, float spacing);

}  // namespace pvn3d
