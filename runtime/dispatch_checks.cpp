#include "runtime/dispatch_checks.h"

#include <algorithm>
#include <cctype>

#include "runtime/error.h"

namespace pvn3d {

namespace {

bool same_name(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::string describe(const PushMember& m) {
  return "'" + m.name + "' (" + m.type_str() + " at byte " + std::to_string(m.offset) + ")";
}

Access shader_access(const BindingInfo& b) {
  if (b.readable && b.writable) return Access::kReadWrite;
  return b.writable ? Access::kWrite : Access::kRead;
}

}  // namespace

const char* access_name(Access access) {
  switch (access) {
    case Access::kRead:
      return "read";
    case Access::kWrite:
      return "write";
    case Access::kReadWrite:
      return "read-write";
  }
  return "?";
}

void check_push_constants(const std::string& shader, const ShaderInterface& iface,
                          size_t push_bytes, std::span<const PushMember> fields) {
  const std::vector<PushMember>& want = iface.push_members;
  const std::string where = "shader " + shader + ": push constants: ";
  for (size_t i = 0; i < std::min(want.size(), fields.size()); ++i) {
    const PushMember& s = want[i];
    const PushMember& c = fields[i];
    if (!same_name(s.name, c.name) || s.offset != c.offset || s.scalar != c.scalar ||
        s.components != c.components || s.array_length != c.array_length)
      throw GraphError(where + "member " + std::to_string(i) + " is " + describe(s) +
                       " in the shader but " + describe(c) + " in the op's struct");
  }
  if (want.size() != fields.size()) {
    const bool shader_longer = want.size() > fields.size();
    const PushMember& extra = shader_longer ? want[fields.size()] : fields[want.size()];
    throw GraphError(where + "the shader declares " + std::to_string(want.size()) +
                     " members, the op's struct " + std::to_string(fields.size()) + "; " +
                     (shader_longer ? "the op lacks " : "the shader lacks ") + describe(extra));
  }
  const size_t padded = (iface.push_constant_bytes + 15) / 16 * 16;
  if (push_bytes < iface.push_constant_bytes || push_bytes > padded)
    throw GraphError(where + "the shader's block is " + std::to_string(iface.push_constant_bytes) +
                     " bytes, the op's struct " + std::to_string(push_bytes) +
                     " (a member missing from PVN3D_PUSH_FIELDS?)");
}

void check_binding(const std::string& shader, size_t index, const BindingInfo& declared,
                   const Binding& bound, const std::string& tensor_name) {
  const std::string what =
      "shader " + shader + " binding " + std::to_string(index) + " ('" + tensor_name + "'): ";
  if (bound.kind != declared.kind)
    throw GraphError(what + "the shader declares a " + descriptor_kind_name(declared.kind) +
                     " but the op bound a " + descriptor_kind_name(bound.kind));
  const Access expected = shader_access(declared);
  if (bound.access != expected)
    throw GraphError(what + "the op declares " + access_name(bound.access) +
                     " access but the shader's declaration allows " + access_name(expected) +
                     " (mark the binding readonly / writeonly in the shader, or bind it with "
                     "Binding::" +
                     (expected == Access::kRead    ? "read"
                      : expected == Access::kWrite ? "write"
                                                   : "read_write") +
                     ")");
}

}  // namespace pvn3d
