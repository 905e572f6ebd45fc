// The network alone, on raw input tensors given in a safetensors file, for people checking their
// own checkpoint (converted by tools/convert_checkpoint.py) against their PyTorch: the same
// inputs through both, outputs compared (`pvn3d run-model`).
//
// Two layouts are read, recognised by the tensor names:
//   channel-major (ours, the golden files'): rgb [3, H, W], cloud [3 + F, N], choose [N]
//     -> seg [classes, N], kp [3 K, N] (channel k * 3 + c), ctr [3, N]
//   official (PVN3D's forward, model(cld_rgb_nrm, rgb, choose)): rgb [1, 3, H, W],
//     cld_rgb_nrm [1, N, 3 + F], choose [1, 1, N]
//     -> pred_rgbd_seg [1, N, classes], pred_kp_of [1, K, N, 3], pred_ctr_of [1, 1, N, 3]
// A leading batch dimension of 1 is optional everywhere. Floats are F32, choose is I32 or I64.
// N is any count from the network's first FPS centres to the model's limit (NetworkLimits).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host/model_file.h"
#include "host/safetensors.h"

namespace pvn3d {

class Context;

enum class TensorLayout { kChannelMajor, kOfficial };

struct NamedTensor {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> data;
};

struct NetworkRun {
  TensorLayout layout = TensorLayout::kChannelMajor;
  int num_points = 0;
  std::vector<NamedTensor> outputs;  // the three heads, in `layout`
  std::vector<std::string> ignored;  // input tensors that are neither inputs nor outputs
};

// The device result of `model`'s network on `inputs`. Throws FileError naming `source` and the
// tensor for a missing, mis-shaped, mistyped or non-finite input, or a choose index outside the
// image.
NetworkRun run_network(Context& ctx, const Model& model, const SafetensorsFile& inputs,
                       const std::string& source);

// One output compared with the tensor of the same name in the inputs file (the reference), by
// the conformance rule of the tests: every element within 1e-3 absolute or relative, NMSE =
// sum (a - b)^2 / sum b^2 <= 1e-7, no NaN.
struct OutputComparison {
  std::string name;
  bool shape_ok = true;
  double max_abs = 0, max_rel = 0, nmse = 0;
  size_t mismatches = 0, count = 0;
  bool pass = false;
};
// The outputs that have a reference of the same name in `inputs` (none: an empty list).
std::vector<OutputComparison> compare_with_references(const NetworkRun& run,
                                                      const SafetensorsFile& inputs);

}  // namespace pvn3d
