// A minimal SPIR-V reader: just enough of a compute shader's interface to build its descriptor
// set layout and to check every dispatch against it: each binding's kind and access (readonly /
// writeonly), each push-constant member's name, offset and type, and the local size. Only
// descriptor set 0 is supported; that is all our shaders use.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pvn3d {

enum class DescriptorKind {
  kStorageBuffer,       // buffer { ... }
  kUniformTexelBuffer,  // textureBuffer / samplerBuffer, read with texelFetch
  kStorageTexelBuffer,  // imageBuffer
};

const char* descriptor_kind_name(DescriptorKind kind);

// How a shader may touch a binding: GLSL `readonly` (SPIR-V NonWritable) forbids writes,
// `writeonly` (NonReadable) forbids reads; uniform texel buffers are read-only by nature.
struct BindingInfo {
  DescriptorKind kind = DescriptorKind::kStorageBuffer;
  bool readable = true;
  bool writable = true;
};

enum class ScalarType { kI32, kU32, kF32 };
const char* scalar_type_name(ScalarType type);

// One member of a push-constant block, as the shader declares it (name from the SPIR-V debug
// names) or as an op's C++ struct declares it (runtime/push_constants.h).
struct PushMember {
  std::string name;
  uint32_t offset = 0;
  ScalarType scalar = ScalarType::kU32;
  uint32_t components = 1;       // 1 for a scalar, 2..4 for a vector
  uint32_t array_length = 0;     // 0 when not an array
  std::string type_str() const;  // "uint", "vec4", "uint[4]"
};

struct ShaderInterface {
  // bindings[i] describes binding i; shaders must number their bindings 0..n-1.
  std::vector<BindingInfo> bindings;
  uint32_t push_constant_bytes = 0;
  std::vector<PushMember> push_members;  // in declaration order
  // Local size: the literal value, or the default of the specialisation constant in spec_id.
  std::array<uint32_t, 3> local_size{1, 1, 1};
  std::array<int, 3> local_size_spec_id{-1, -1, -1};
};

// Throws pvn3d::Error naming `shader_name` when the module is malformed or uses something we do
// not support (descriptor sets other than 0, arrays of descriptors, gaps in binding numbers).
ShaderInterface reflect_compute_shader(std::span<const uint32_t> words,
                                       const std::string& shader_name);

}  // namespace pvn3d
