// cluster_instances: instances from the converged centre seeds of each class (mean_shift outputs
// on class groups). Per class, the densest seed not yet taken names a mode and takes every
// untaken seed that converged within the bandwidth of it; a mode with at least `min_votes`
// seeds becomes an instance, up to `per_class` of them. per_class = 1, min_votes = 1 is PVN3D's
// single instance per class (the mean-shift mode).
//
// Inputs: seeds [1, N, 4] f32, density [1, N] i32, offsets [classes + 1] i32.
// Outputs: 0 table [classes * per_class, 8] f32, row g * per_class + m for instance m of class g:
//            x, y, z, seeds merged (0: no instance), class, density of its seed, its slot, 0
//          1 taken [N] i32 scratch
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

constexpr int kInstanceTableWidth = 8;

struct ClusterInstancesOptions {
  int per_class = 1;
  int min_votes = 1;
  float bandwidth = 0.08f;
  // Modes looked at per class before giving up on filling per_class (small ones are skipped).
  int rounds = 0;  // 0: 4 * per_class
};

class ClusterInstancesOp : public Op {
 public:
  explicit ClusterInstancesOp(ClusterInstancesOptions options);
  std::string type() const override { return "cluster_instances"; }
  size_t num_outputs() const override { return 2; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  ClusterInstancesOptions options_;
};

TensorId add_cluster_instances(Graph& g, const std::string& name, TensorId seeds, TensorId density,
                               TensorId offsets, const ClusterInstancesOptions& options);

std::vector<float> cluster_instances_reference(std::span<const float> seeds,
                                               std::span<const int32_t> density,
                                               std::span<const int32_t> offsets,
                                               const ClusterInstancesOptions& options);

}  // namespace pvn3d::kernels
