// The interface between the graph executor (runtime/) and the ops (kernels/). The executor knows
// nothing about what an op computes: it asks the op for its output shapes, then lets it record its
// dispatches once, at compile time, through an OpRecorder.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/device_info.h"
#include "runtime/pipeline.h"
#include "runtime/push_constants.h"
#include "runtime/tensor.h"
#include "runtime/vulkan_api.h"

namespace pvn3d {

class Context;
class VariantTuner;

struct TensorId {
  uint32_t index = UINT32_MAX;
  bool valid() const { return index != UINT32_MAX; }
  bool operator==(const TensorId& o) const { return index == o.index; }
};

// A tensor as an op sees it while recording.
struct BoundTensor {
  TensorId id;
  TensorDesc desc;
};

enum class Access { kRead, kWrite, kReadWrite };

// One descriptor of a dispatch: which tensor, bound how, accessed how. The executor turns this
// into a sub-range of an arena (never VK_WHOLE_SIZE) and tracks the access for barriers.
struct Binding {
  BoundTensor tensor;
  DescriptorKind kind = DescriptorKind::kStorageBuffer;
  Access access = Access::kRead;
  VkFormat texel_format = VK_FORMAT_UNDEFINED;  // texel buffers only

  static Binding read(const BoundTensor& t) {
    return {t, DescriptorKind::kStorageBuffer, Access::kRead};
  }
  static Binding write(const BoundTensor& t) {
    return {t, DescriptorKind::kStorageBuffer, Access::kWrite};
  }
  static Binding read_write(const BoundTensor& t) {
    return {t, DescriptorKind::kStorageBuffer, Access::kReadWrite};
  }
  static Binding texel_read(const BoundTensor& t, VkFormat format) {
    return {t, DescriptorKind::kUniformTexelBuffer, Access::kRead, format};
  }
};

class OpRecorder {
 public:
  virtual ~OpRecorder() = default;
  virtual const DeviceInfo& device() const = 0;
  // The context's forced variant for op family `family` (ContextOptions::variant_overrides);
  // empty when the op should choose.
  virtual std::string variant_override(const std::string& family) const = 0;
  // The context, for ops that time their candidate variants on it (kernels/gemm.cpp), and its
  // variant tuner (ContextOptions::autotune), nullptr when the op should use its fixed rule.
  virtual Context& context() const = 0;
  virtual VariantTuner* tuner() const = 0;
  // True when `format` can be read as a uniform texel buffer of `elements` texels on this device.
  virtual bool texel_buffer_fits(VkFormat format, uint64_t elements) const = 0;
  virtual const Pipeline& pipeline(const ShaderCode& code, const SpecConstants& spec) = 0;
  // Records one dispatch. `push` holds the shader's push-constant block and `push_fields`
  // describes it member by member; both are checked against the shader (runtime/
  // dispatch_checks.h), as are the bindings' kinds and accesses.
  virtual void dispatch(const Pipeline& pipeline, std::span<const Binding> bindings,
                        std::span<const std::byte> push, std::span<const PushMember> push_fields,
                        std::array<uint32_t, 3> groups) = 0;

  // The usual form: `Push` declares its members with PVN3D_PUSH_FIELDS (runtime/
  // push_constants.h); NoPush for shaders without push constants.
  template <typename Push>
  void dispatch(const Pipeline& pipeline, std::span<const Binding> bindings, const Push& push,
                std::array<uint32_t, 3> groups) {
    static_assert(std::is_trivially_copyable_v<Push>, "push structs are copied as bytes");
    const std::vector<PushMember> fields = Push::push_fields();
    if constexpr (std::is_same_v<Push, NoPush>) {
      dispatch(pipeline, bindings, std::span<const std::byte>(), fields, groups);
    } else {
      dispatch(pipeline, bindings, std::as_bytes(std::span<const Push>(&push, 1)), fields, groups);
    }
  }
};

class Op {
 public:
  virtual ~Op() = default;
  // The op's name in messages and profiles: "gemm", "add", ...
  virtual std::string type() const = 0;
  virtual size_t num_outputs() const { return 1; }
  // Output descriptions from input descriptions; throws (any std::exception) with a message that
  // says which input is wrong and why. The executor prefixes the node's name.
  virtual std::vector<TensorDesc> infer(const std::vector<TensorDesc>& inputs) const = 0;
  // Records the op's dispatches. Called once per compile.
  virtual void record(OpRecorder& rec, const std::vector<BoundTensor>& inputs,
                      const std::vector<BoundTensor>& outputs) const = 0;
  // Floating-point operations per run (multiply-add = 2), for profiles; 0 when not meaningful.
  virtual double flops(const std::vector<TensorDesc>& inputs,
                       const std::vector<TensorDesc>& outputs) const {
    (void)inputs;
    (void)outputs;
    return 0;
  }
};

// Workgroup count for `items` invocations at `local` per group along x, spilling into y when x
// would pass the device's limit (65535 on many devices). Shaders recover the flat index with
// gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x.
std::array<uint32_t, 3> grid_1d(uint64_t items, uint32_t local, const DeviceLimits& limits);

}  // namespace pvn3d
