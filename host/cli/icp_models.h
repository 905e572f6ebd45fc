// The ICP models of `pvn3d estimate --icp-models DIR` and `pvn3d eval --icp`: BOP meshes
// DIR/obj_000001.ply, obj_000002.ply, ... (millimetres), class c from obj_{c}.ply, up to the first
// missing file; each sampled to at most 2000 vertices, in metres. Index 0 (background) is empty.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace pvn3d::cli {

// Throws FileError naming `dir` and `option` (the option it came from) when it is not a folder or
// holds no obj_000001.ply.
std::vector<std::vector<std::array<float, 3>>> load_icp_models(const std::string& dir,
                                                               const std::string& option);

}  // namespace pvn3d::cli
