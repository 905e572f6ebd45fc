// The sizes of one PVN3D network. The architecture is fixed (ResNet34-PSPNet RGB branch,
// PointNet++ MSG point branch, DenseFusion, three heads; docs/pvn3d-notes.md section 4); a
// configuration says how wide and how big each part is.
//
// Three configurations are defined here and in tools/pvn3d_ref/config.py (a test keeps them
// equal): `full` (the official sizes), `tiny` (the same structure with a 48 x 64 image, 512 points
// and narrow layers) that every test and golden file uses, and `compact` (120 x 160, 1024 points,
// narrow layers: the shipped trained model, models/compact.pvn3d). A model file stores its
// configuration in its metadata (to_json / from_json), so any other sizes load as well.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace pvn3d {

// The bounds of every size a configuration may claim. validate() checks them, and model files
// are validated when they are parsed, before anything is allocated for the sizes they claim: a
// model whose metadata claimed a 65536 x 65536 image used to make the estimator allocate tens of
// GB on the host (the sampling order of every pixel) before any check refused it.
struct NetworkLimits {
  // The image: the official model runs 640 x 480; at 4096 x 4096 its activations alone would be
  // far beyond any device's memory, and the host's per-pixel arrays 64 MiB each.
  static constexpr int kMaxImageSide = 4096;
  // Points per frame: group_by_label and mean_shift run one workgroup over all points and are
  // built for at most 49152 (kernels/group_by_label.cpp, kernels/mean_shift.cpp); the normals
  // of the sampled points mode (knn_normals) take at most 30000 (kernels/knn_normals.cpp).
  static constexpr int kMaxPoints = 49152;
  static constexpr int kMaxPointsSampledNormals = 30000;
  // Classes (with the background): group_by_label sorts into at most 2048 groups, and voting
  // with several instances per class uses classes x 4 of them by default.
  static constexpr int kMaxClasses = 512;
  // Keypoints per object (the official models use 8; every one is a mean-shift per instance).
  static constexpr int kMaxKeypoints = 64;
  // Any layer's width, any list's length, ResNet blocks per stage, pooling sizes, neighbours.
  static constexpr int kMaxWidth = 16384;
  static constexpr int kMaxListLength = 16;
  static constexpr int kMaxBlocks = 64;
  static constexpr int kMaxPoolSize = 64;
  static constexpr int kMaxNeighbours = 1024;
  static constexpr float kMaxRadius = 100.0f;  // metres, for a ball query
};

struct ResNetConfig {
  int stem = 64;                                    // conv1 7x7 s2 output channels
  std::array<int, 4> widths = {64, 128, 256, 512};  // layer1..layer4 (BasicBlocks)
  std::array<int, 4> blocks = {3, 4, 6, 3};
  // layer1 stride 1, layer2 stride 2, layer3/4 stride 1 and NOT dilated (docs/pvn3d-notes.md 2):
  // output stride 8 always.
};

struct PspConfig {
  std::vector<int> pool_sizes = {1, 2, 3, 6};  // adaptive average pools over layer4's output
  int bottleneck = 1024;                       // 1x1 conv over [stages..., feats] + ReLU
  std::array<int, 3> up = {256, 64, 64};       // up_1..up_3: bilinear x2 then 3x3 conv + BN + PReLU
  int embedding = 128;                         // `final` 1x1 conv, no activation: per-pixel feature
};

struct SaScaleConfig {
  float radius = 0;
  int nsample = 0;
  std::vector<int> mlp;  // output widths of the shared MLP (its input is 3 + the level's features)
};

struct SaConfig {
  int npoint = 0;
  std::vector<SaScaleConfig> scales;
  int out_channels() const;  // sum of each scale's last MLP width
};

struct PointNetConfig {
  int input_features = 6;            // rgb (0-255) and normals; xyz travels separately
  std::vector<SaConfig> sa;          // SA1..SA4
  std::vector<std::vector<int>> fp;  // FP_modules[0..3] MLP widths; run FP[3] first, FP[0] last
  // Input width of FP_modules[i]: interpolated features + skip features (docs/pvn3d-notes.md 4.2).
  int fp_in_channels(size_t i) const;
  int out_channels() const;  // FP_modules[0]'s last width: the per-point feature
};

struct FusionConfig {
  int conv2 = 256;  // conv2_rgb and conv2_cld widths (each)
  int conv3 = 512;
  int conv4 = 1024;  // averaged over all points and broadcast back
};

struct HeadsConfig {
  std::vector<int> seg = {1024, 512, 128};  // hidden widths of SEG_layer (M_S)
  std::vector<int> kp = {1024, 512, 256};   // KpOF_layer (M_K); note the 256
  std::vector<int> ctr = {1024, 512, 128};  // CtrOf_layer (M_C)
};

struct NetworkConfig {
  std::string name;
  int height = 480;
  int width = 640;
  int num_points = 12288;
  int num_classes = 22;  // including background
  int num_keypoints = 8;
  ResNetConfig resnet;
  PspConfig psp;
  PointNetConfig pointnet;
  FusionConfig fusion;
  HeadsConfig heads;

  static NetworkConfig full(int num_classes = 22);
  static NetworkConfig tiny(int num_classes = 4);
  static NetworkConfig compact(int num_classes = 6);
  // `full`, `tiny` or `compact`; num_classes 0 keeps the configuration's default. Throws
  // std::invalid_argument listing the known names.
  static NetworkConfig named(const std::string& name, int num_classes = 0);

  int rgb_feature_channels() const { return psp.embedding; }
  int point_feature_channels() const { return pointnet.out_channels(); }
  // Width of the DenseFusion output the heads read: [feat_1, feat_2, global].
  int fused_channels() const;

  // Throws std::invalid_argument naming the field when the sizes are inconsistent (image not a
  // multiple of 8, empty lists, non-positive widths, more SA centres than points, ...) or beyond
  // NetworkLimits.
  void validate() const;
  nlohmann::json to_json() const;
  // Reads and validates; throws std::invalid_argument naming the missing or malformed field
  // (an integer field that is not an integer, or does not fit an int, is named too).
  static NetworkConfig from_json(const nlohmann::json& j);
};

}  // namespace pvn3d
