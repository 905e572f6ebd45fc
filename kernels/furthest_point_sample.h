// Farthest point sampling (PointNet++ `furthest_point_sample` + `gather_operation` of the picked
// coordinates): npoint indices into a 3 x N cloud, each pick the point farthest from all earlier
// picks. Semantics of the official CUDA kernel (shaders/furthest_point_sample.comp says them in
// full): first pick index 0, distances start at 1e10, points with |p|^2 <= 1e-3 are never picked,
// float32 squared distances summed x, y, z without FMA, ties to the LOWEST index (our rule, the
// same on every device).
//
// What npoint larger than the usable points gives: once every distinct usable point is picked all
// running distances are 0 and every further pick is the lowest-index usable point; with no usable
// point at all (every |p|^2 <= 1e-3) every pick is index 0, as in the official kernel, whose
// running best starts at index 0.
//
// Three implementations, identical results (bench/RESULTS.md, "point branch" and "FPS: subgroup
// reduction", has the measurements):
//   - kLoop (shaders/furthest_point_sample.comp): one workgroup loops over the picks with the
//     points in registers and reduces each pick through a radix-8 tree in shared memory, one
//     barrier per level (3 per pick at 64 invocations, 5 at 1024). 4-5x faster than kStep on
//     lavapipe at N = 12288; auto picks it where the cloud fits (at most 256 points per
//     invocation) on devices without subgroup arithmetic in compute shaders.
//   - kSubgroup (shaders/furthest_point_sample_subgroup.comp): the same loop, each pick reduced
//     with subgroupMax / subgroupMin within each subgroup, one shared slot per subgroup and ONE
//     barrier per pick, for any subgroup size. Needs subgroup basic + arithmetic operations in
//     compute shaders (DeviceLimits::subgroup_compute_ops); forcing it on a device without them
//     is an error naming what is missing. Auto picks it where the cloud fits and the device has
//     them: on lavapipe 1.3x faster than kLoop at N = 12288 on Mesa 22.3, 1.1x on Mesa 25.0. On
//     GPUs NOT YET MEASURED: scripts/gpu-check.sh runs its conformance cases there and times it
//     inside the full network (pvn3d-bench's per-node profile).
//   - kStep (shaders/furthest_point_sample_step.comp): one dispatch per pick over several
//     workgroups, for any N; auto picks it for larger clouds.
// PVN3D_FPS=loop|subgroup|step (ContextOptions::variant_overrides["fps"]) forces a variant where
// FpsOptions::variant is auto.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/device_info.h"
#include "runtime/enum_names.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

enum class FpsVariant { kAuto, kLoop, kStep, kSubgroup };
inline constexpr EnumName<FpsVariant> kFpsVariantNames[] = {{FpsVariant::kAuto, "auto"},
                                                            {FpsVariant::kLoop, "loop"},
                                                            {FpsVariant::kStep, "step"},
                                                            {FpsVariant::kSubgroup, "subgroup"}};

const char* fps_variant_name(FpsVariant v);
// Throws std::invalid_argument listing the valid names.
FpsVariant parse_fps_variant(const std::string& name);

// Whether the device's compute shaders have the subgroup variant's operations (basic, arithmetic).
bool fps_subgroup_supported(const DeviceInfo& device);
// The variant FurthestPointSampleOp runs for N points at `local` invocations per workgroup:
// `requested`, or where that is auto the `forced` name (PVN3D_FPS, empty for none), or the
// device's choice (see above). Throws std::invalid_argument when the subgroup variant is asked for
// on a device without its operations, or a single-workgroup variant for a cloud larger than it
// holds.
FpsVariant resolve_fps_variant(FpsVariant requested, const std::string& forced,
                               const DeviceInfo& device, uint32_t n, uint32_t local);

struct FpsOptions {
  FpsVariant variant = FpsVariant::kAuto;
  // Invocations per workgroup; 0 picks the default for the device (a power of two).
  uint32_t local = 0;
  // kStep only: workgroups per dispatch, at most kFpsMaxGroups; 0 picks the default.
  uint32_t groups = 0;
  // kLoop and kSubgroup: picks per dispatch (the loop resumes in the next dispatch); 0 picks the
  // default. Tests set it small to exercise the resumption.
  uint32_t picks_per_dispatch = 0;
};

constexpr uint32_t kFpsMaxGroups = 64;

class FurthestPointSampleOp : public Op {
 public:
  FurthestPointSampleOp(int64_t npoint, FpsOptions options);
  std::string type() const override { return "furthest_point_sample"; }
  // Outputs: idx [npoint] i32, centres [3, npoint] f32 (the picked coordinates), and a u32
  // scratch [N + 4 x kFpsMaxGroups] (running distances, step candidates) that nothing else reads.
  size_t num_outputs() const override { return 3; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t npoint_;
  FpsOptions options_;
};

struct FpsResult {
  TensorId idx;      // [npoint] i32
  TensorId centres;  // [3, npoint] f32
};

// xyz is [3, N]; npoint >= 1 (it may exceed N: see above).
FpsResult add_furthest_point_sample(Graph& g, const std::string& name, TensorId xyz, int64_t npoint,
                                    FpsOptions options = {});

// CPU reference: the indices, and the picked coordinates as [3, npoint].
struct FpsReference {
  std::vector<int32_t> idx;
  std::vector<float> centres;
};
FpsReference furthest_point_sample_reference(std::span<const float> xyz, int64_t n, int64_t npoint);

}  // namespace pvn3d::kernels
