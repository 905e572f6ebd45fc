// The checks every dispatch passes before it is recorded: what an op hands the executor must be
// what the shader declares (runtime/spirv_reflect.h). Pure functions, so that each rule has a
// unit test without a device. Each throws GraphError naming the shader and the part that differs.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "runtime/op.h"
#include "runtime/spirv_reflect.h"

namespace pvn3d {

const char* access_name(Access access);

// The op's push-constant members must be the shader's: same count and order, same names
// (compared ignoring case), offsets and types; `push_bytes` may exceed the shader's block only by
// the C++ struct's tail padding (it is rounded up to 16 bytes at most).
void check_push_constants(const std::string& shader, const ShaderInterface& iface,
                          size_t push_bytes, std::span<const PushMember> fields);

// Binding `index` must have the kind the shader declares, and the op's declared access must be
// exactly the shader's: read for `readonly` (or a uniform texel buffer), write for `writeonly`,
// read-write for a buffer with neither. The hazard tracker trusts the declared access, so a
// binding declared read that the shader writes would hide a write from it.
void check_binding(const std::string& shader, size_t index, const BindingInfo& declared,
                   const Binding& bound, const std::string& tensor_name);

}  // namespace pvn3d
