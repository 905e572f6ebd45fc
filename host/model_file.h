// The model file (docs/model-format.md): safetensors with the official PVN3D weight names and
// metadata that says how to interpret them. Model files are untrusted input: load_model()
// validates everything before anything is used and refuses with an error naming the tensor or
// field at fault.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/network_config.h"
#include "host/weights.h"
#include "pvn3d/error.h"
#include "runtime/error.h"

namespace pvn3d {

// ModelError (include/pvn3d/error.h): the model file is missing or malformed.

using Vec3 = std::array<float, 3>;

struct ObjectInfo {
  std::string name;
  std::vector<Vec3> keypoints;  // num_keypoints, metres, object frame
  std::array<Vec3, 8> corners{};
  Vec3 center{};  // mean of the corners
  float radius = 0;
  float diameter = 0;
  bool symmetric = false;
  // Optional (empty in older files): points spread evenly over the surface with their outward
  // unit normals and the surface's area (m^2), for checking a pose against the observed depth.
  std::vector<Vec3> surface_points, surface_normals;
  float surface_area = 0;
};

enum class ChannelOrder { kRgb, kBgr };
enum class NormalsMode { kFullCloud, kSampled };

struct InputSpec {
  ChannelOrder channel_order = ChannelOrder::kRgb;
  bool fill_depth_holes = false;
  NormalsMode normals = NormalsMode::kSampled;
  int min_points = 400;
};

struct VotingSpec {
  float bandwidth = 0.08f;
  bool use_center_filter = true;
  bool refine_mask = true;
};

struct Model {
  NetworkConfig config;
  std::vector<std::string> classes;  // num_classes, [0] = background
  std::vector<ObjectInfo> objects;   // num_classes - 1, for classes 1..
  InputSpec input;
  VotingSpec voting;
  std::string source;
  WeightStore weights;

  // Every value the weights hold, BatchNorm running statistics included (what the file stores).
  int64_t parameter_count() const;
  // The learned parameters alone (PyTorch's parameters(): no running_mean / running_var).
  int64_t learned_parameter_count() const;
  // Every inconsistency between the parts (config, classes, objects, weights), one line each.
  std::vector<std::string> problems() const;
};

// Whether a weight key is a BatchNorm running statistic (a buffer, not a learned parameter).
bool is_running_statistic(const std::string& key);
// The most points per frame the model's input spec supports (NetworkLimits).
int max_points(const InputSpec& input);

// Class and object names: printable text without quotes or backslashes, at most this long.
constexpr size_t kMaxNameBytes = 256;
// Objects larger than this radius (metres) are refused: such a value is millimetres given as
// metres, and it would scale every pose it takes part in.
constexpr float kMaxObjectSize = 10.0f;
// Surface samples per object a model file may hold.
constexpr size_t kMaxSurfacePointsInFile = 4096;
// "" when `name` is a valid class or object name, else what is wrong with it.
std::string name_problem(const std::string& name);
// `name` in double quotes with quotes, backslashes and control characters escaped, for messages.
std::string escaped_name(const std::string& name);

constexpr const char* kModelFormat = "pvn3d-vk-model";
constexpr const char* kModelFormatVersion = "1";

// Throws ModelError naming `path` and what is wrong.
Model load_model(const std::string& path);
Model parse_model(std::span<const std::byte> bytes, const std::string& name);
std::vector<std::byte> serialize_model(const Model& model);
void save_model(const Model& model, const std::string& path);

// A model with random weights (random_weights) and made-up objects, for tests and for running
// the pipeline before any training: every object is a 0.1 m cube with its corners as keypoints.
Model make_random_model(const NetworkConfig& config, uint32_t seed);

}  // namespace pvn3d
