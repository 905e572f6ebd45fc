// A minimal SPIR-V reader: just enough of a compute shader's interface to build its descriptor
// set layout and to check every dispatch against it (binding kinds, push-constant size, local
// size). Only descriptor set 0 is supported; that is all our shaders use.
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

struct ShaderInterface {
  // bindings[i] is the kind of binding i; shaders must number their bindings 0..n-1.
  std::vector<DescriptorKind> bindings;
  uint32_t push_constant_bytes = 0;
  // Local size: the literal value, or the default of the specialisation constant in spec_id.
  std::array<uint32_t, 3> local_size{1, 1, 1};
  std::array<int, 3> local_size_spec_id{-1, -1, -1};
};

// Throws pvn3d::Error naming `shader_name` when the module is malformed or uses something we do
// not support (descriptor sets other than 0, arrays of descriptors, gaps in binding numbers).
ShaderInterface reflect_compute_shader(std::span<const uint32_t> words,
                                       const std::string& shader_name);

}  // namespace pvn3d
