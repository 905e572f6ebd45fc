#include "runtime/spirv_reflect.h"

#include <array>
#include <map>
#include <optional>
#include <set>
#include <tuple>
#include <utility>

#include "runtime/error.h"

namespace pvn3d {

namespace {

// The opcodes, decorations and enumerants we read (SPIR-V 1.5 specification, section 3).
enum Op : uint32_t {
  kOpMemberName = 6,
  kOpEntryPoint = 15,
  kOpExecutionMode = 16,
  kOpTypeInt = 21,
  kOpTypeFloat = 22,
  kOpTypeVector = 23,
  kOpTypeImage = 25,
  kOpTypeSampledImage = 27,
  kOpTypeArray = 28,
  kOpTypeRuntimeArray = 29,
  kOpTypeStruct = 30,
  kOpTypePointer = 32,
  kOpConstant = 43,
  kOpSpecConstant = 50,
  kOpSpecConstantComposite = 51,
  kOpConstantComposite = 44,
  kOpVariable = 59,
  kOpDecorate = 71,
  kOpMemberDecorate = 72,
  kOpExecutionModeId = 331,
};
constexpr uint32_t kDecorationSpecId = 1;
constexpr uint32_t kDecorationBufferBlock = 3;
constexpr uint32_t kDecorationArrayStride = 6;
constexpr uint32_t kDecorationBuiltIn = 11;
constexpr uint32_t kDecorationNonWritable = 24;
constexpr uint32_t kDecorationNonReadable = 25;
constexpr uint32_t kDecorationBinding = 33;
constexpr uint32_t kDecorationDescriptorSet = 34;
constexpr uint32_t kDecorationOffset = 35;
constexpr uint32_t kBuiltInWorkgroupSize = 25;
constexpr uint32_t kExecutionModeLocalSize = 17;
constexpr uint32_t kExecutionModeLocalSizeId = 38;
constexpr uint32_t kExecutionModelGLCompute = 5;
constexpr uint32_t kStorageUniformConstant = 0;
constexpr uint32_t kStorageUniform = 2;
constexpr uint32_t kStoragePushConstant = 9;
constexpr uint32_t kStorageStorageBuffer = 12;
constexpr uint32_t kDimBuffer = 5;

struct TypeInfo {
  uint32_t op = 0;
  std::vector<uint32_t> operands;  // the words after the result id
};

class Reader {
 public:
  Reader(std::span<const uint32_t> words, const std::string& name) : words_(words), name_(name) {}

  ShaderInterface read() {
    if (words_.size() < 5 || words_[0] != 0x07230203u) fail("not a SPIR-V module (bad magic)");
    for (size_t i = 5; i < words_.size();) {
      const uint32_t op = words_[i] & 0xffffu;
      const uint32_t count = words_[i] >> 16;
      if (count == 0 || i + count > words_.size()) fail("truncated instruction");
      parse(op, words_.subspan(i + 1, count - 1));
      i += count;
    }
    if (!compute_entry_) fail("has no GLCompute entry point");
    return build();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("shader '" + name_ + "': " + what);
  }

  void parse(uint32_t op, std::span<const uint32_t> a) {
    switch (op) {
      case kOpEntryPoint:
        if (!a.empty() && a[0] == kExecutionModelGLCompute) compute_entry_ = true;
        break;
      case kOpExecutionMode:
        if (a.size() >= 5 && a[1] == kExecutionModeLocalSize) local_literal_ = {a[2], a[3], a[4]};
        break;
      case kOpExecutionModeId:
        if (a.size() >= 5 && a[1] == kExecutionModeLocalSizeId) local_ids_ = {a[2], a[3], a[4]};
        break;
      case kOpTypeInt:
      case kOpTypeFloat:
      case kOpTypeVector:
      case kOpTypeImage:
      case kOpTypeSampledImage:
      case kOpTypeArray:
      case kOpTypeRuntimeArray:
      case kOpTypeStruct:
      case kOpTypePointer:
        if (a.empty()) fail("malformed type instruction");
        types_[a[0]] = TypeInfo{op, std::vector<uint32_t>(a.begin() + 1, a.end())};
        break;
      case kOpConstant:
      case kOpSpecConstant:
        if (a.size() >= 3) constants_[a[1]] = a[2];
        break;
      case kOpSpecConstantComposite:
      case kOpConstantComposite:
        if (a.size() >= 2) composites_[a[1]] = std::vector<uint32_t>(a.begin() + 2, a.end());
        break;
      case kOpVariable:
        if (a.size() >= 3) variables_.push_back({a[1], a[0], a[2]});
        break;
      case kOpDecorate:
        if (a.size() >= 2) {
          const uint32_t value = a.size() >= 3 ? a[2] : 0;
          decorations_[{a[0], a[1]}] = value;
        }
        break;
      case kOpMemberDecorate:
        if (a.size() >= 4 && a[2] == kDecorationOffset) member_offsets_[{a[0], a[1]}] = a[3];
        if (a.size() >= 3) member_decorations_.insert({a[0], a[1], a[2]});
        break;
      case kOpMemberName:
        if (a.size() >= 3) member_names_[{a[0], a[1]}] = literal_string(a.subspan(2));
        break;
      default:
        break;
    }
  }

  // A SPIR-V literal string: UTF-8 bytes packed little-endian into words, nul-terminated.
  static std::string literal_string(std::span<const uint32_t> words) {
    std::string out;
    for (uint32_t w : words) {
      for (int byte = 0; byte < 4; ++byte) {
        const char c = static_cast<char>((w >> (8 * byte)) & 0xffu);
        if (c == '\0') return out;
        out += c;
      }
    }
    return out;
  }

  bool member_decorated(uint32_t type, uint32_t member, uint32_t deco) const {
    return member_decorations_.count({type, member, deco}) != 0;
  }

  // True when every member of struct `type` carries `deco` (glslang puts a block's readonly /
  // writeonly on each member).
  bool all_members_decorated(uint32_t type, uint32_t deco) const {
    const TypeInfo& t = this->type(type);
    if (t.op != kOpTypeStruct || t.operands.empty()) return false;
    for (uint32_t m = 0; m < t.operands.size(); ++m)
      if (!member_decorated(type, m, deco)) return false;
    return true;
  }

  // The scalar type and component count of a scalar or vector type.
  std::pair<ScalarType, uint32_t> scalar_or_vector(uint32_t id, const std::string& member) const {
    const TypeInfo& t = type(id);
    if (t.op == kOpTypeVector) {
      auto inner = scalar_or_vector(t.operands.at(0), member);
      return {inner.first, t.operands.at(1)};
    }
    if (t.op == kOpTypeInt && t.operands.at(0) == 32)
      return {t.operands.at(1) ? ScalarType::kI32 : ScalarType::kU32, 1};
    if (t.op == kOpTypeFloat && t.operands.at(0) == 32) return {ScalarType::kF32, 1};
    fail("push-constant member '" + member +
         "' has a type other than 32-bit int, uint, float, their vectors and arrays");
  }

  std::vector<PushMember> push_members(uint32_t block) const {
    const TypeInfo& t = type(block);
    if (t.op != kOpTypeStruct) fail("push-constant block is not a struct");
    std::vector<PushMember> members;
    for (uint32_t m = 0; m < t.operands.size(); ++m) {
      PushMember pm;
      auto name = member_names_.find({block, m});
      pm.name = name != member_names_.end() ? name->second : "";
      auto off = member_offsets_.find({block, m});
      if (off == member_offsets_.end()) fail("push-constant member without an Offset");
      pm.offset = off->second;
      uint32_t element = t.operands[m];
      if (type(element).op == kOpTypeArray) {
        auto length = constants_.find(type(element).operands.at(1));
        if (length == constants_.end()) fail("push-constant array of unknown length");
        pm.array_length = length->second;
        element = type(element).operands.at(0);
      }
      std::tie(pm.scalar, pm.components) = scalar_or_vector(element, pm.name);
      members.push_back(pm);
    }
    return members;
  }

  BindingInfo binding_info(uint32_t var_id, uint32_t storage, uint32_t pointee) const {
    BindingInfo info;
    info.kind = descriptor_kind(var_id, storage, pointee);
    if (info.kind == DescriptorKind::kUniformTexelBuffer) {
      info.writable = false;
      return info;
    }
    info.readable = !decoration(var_id, kDecorationNonReadable) &&
                    !all_members_decorated(pointee, kDecorationNonReadable);
    info.writable = !decoration(var_id, kDecorationNonWritable) &&
                    !all_members_decorated(pointee, kDecorationNonWritable);
    return info;
  }

  std::optional<uint32_t> decoration(uint32_t id, uint32_t deco) const {
    auto it = decorations_.find({id, deco});
    if (it == decorations_.end()) return std::nullopt;
    return it->second;
  }

  const TypeInfo& type(uint32_t id) const {
    auto it = types_.find(id);
    if (it == types_.end()) fail("refers to unknown type %" + std::to_string(id));
    return it->second;
  }

  uint32_t type_size(uint32_t id) const {
    const TypeInfo& t = type(id);
    switch (t.op) {
      case kOpTypeInt:
      case kOpTypeFloat:
        return t.operands.at(0) / 8;
      case kOpTypeVector:
        return type_size(t.operands.at(0)) * t.operands.at(1);
      case kOpTypeArray: {
        auto stride = decoration(id, kDecorationArrayStride);
        auto length = constants_.find(t.operands.at(1));
        if (!stride || length == constants_.end()) fail("push-constant array without stride");
        return *stride * length->second;
      }
      case kOpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m < t.operands.size(); ++m) {
          auto off = member_offsets_.find({id, m});
          if (off == member_offsets_.end()) fail("struct member without an Offset");
          end = std::max(end, off->second + type_size(t.operands[m]));
        }
        return end;
      }
      default:
        fail("push-constant block holds a type we cannot size (opcode " + std::to_string(t.op) +
             ")");
    }
  }

  DescriptorKind descriptor_kind(uint32_t var_id, uint32_t storage, uint32_t pointee) const {
    const TypeInfo* t = &type(pointee);
    if (t->op == kOpTypeArray || t->op == kOpTypeRuntimeArray)
      fail("variable %" + std::to_string(var_id) + " is an array of descriptors (unsupported)");
    if (storage == kStorageStorageBuffer) return DescriptorKind::kStorageBuffer;
    if (storage == kStorageUniform) {
      if (decoration(pointee, kDecorationBufferBlock)) return DescriptorKind::kStorageBuffer;
      fail("uses a uniform buffer; our shaders take storage buffers and push constants");
    }
    if (t->op == kOpTypeSampledImage) t = &type(t->operands.at(0));
    if (t->op == kOpTypeImage && t->operands.size() >= 6 && t->operands[1] == kDimBuffer) {
      if (t->operands[5] == 1) return DescriptorKind::kUniformTexelBuffer;
      if (t->operands[5] == 2) return DescriptorKind::kStorageTexelBuffer;
    }
    fail("binding of a kind we do not support (only storage and texel buffers)");
  }

  ShaderInterface build() const {
    ShaderInterface iface;
    std::map<uint32_t, BindingInfo> bindings;
    for (const Variable& v : variables_) {
      const TypeInfo& ptr = type(v.type);
      if (ptr.op != kOpTypePointer) continue;
      const uint32_t pointee = ptr.operands.at(1);
      if (v.storage == kStoragePushConstant) {
        iface.push_constant_bytes = type_size(pointee);
        iface.push_members = push_members(pointee);
        continue;
      }
      if (v.storage != kStorageUniformConstant && v.storage != kStorageUniform &&
          v.storage != kStorageStorageBuffer)
        continue;
      auto binding = decoration(v.id, kDecorationBinding);
      if (!binding) continue;
      if (decoration(v.id, kDecorationDescriptorSet).value_or(0) != 0)
        fail("uses a descriptor set other than 0");
      if (bindings.count(*binding)) fail("declares binding " + std::to_string(*binding) + " twice");
      bindings[*binding] = binding_info(v.id, v.storage, pointee);
    }
    for (const auto& [index, info] : bindings) {
      if (index != iface.bindings.size())
        fail("bindings must be numbered 0..n-1 without gaps (binding " +
             std::to_string(iface.bindings.size()) + " is missing)");
      iface.bindings.push_back(info);
    }

    // Local size: a WorkgroupSize built-in composite wins over the execution modes, as in the spec.
    iface.local_size = local_literal_;
    std::optional<std::array<uint32_t, 3>> ids = local_ids_;
    for (const auto& [id, parts] : composites_) {
      if (decoration(id, kDecorationBuiltIn) == kBuiltInWorkgroupSize && parts.size() == 3)
        ids = std::array<uint32_t, 3>{parts[0], parts[1], parts[2]};
    }
    if (ids) {
      for (int d = 0; d < 3; ++d) {
        auto value = constants_.find((*ids)[d]);
        if (value == constants_.end()) fail("local size refers to an unknown constant");
        iface.local_size[d] = value->second;
        if (auto spec = decoration((*ids)[d], kDecorationSpecId))
          iface.local_size_spec_id[d] = static_cast<int>(*spec);
      }
    }
    return iface;
  }

  struct Variable {
    uint32_t id, type, storage;
  };

  std::span<const uint32_t> words_;
  const std::string& name_;
  bool compute_entry_ = false;
  std::array<uint32_t, 3> local_literal_{1, 1, 1};
  std::optional<std::array<uint32_t, 3>> local_ids_;
  std::map<uint32_t, TypeInfo> types_;
  std::map<uint32_t, uint32_t> constants_;
  std::map<uint32_t, std::vector<uint32_t>> composites_;
  std::vector<Variable> variables_;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> decorations_;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> member_offsets_;
  std::map<std::pair<uint32_t, uint32_t>, std::string> member_names_;
  std::set<std::array<uint32_t, 3>> member_decorations_;  // {struct, member, decoration}
};

}  // namespace

const char* descriptor_kind_name(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kStorageBuffer:
      return "storage buffer";
    case DescriptorKind::kUniformTexelBuffer:
      return "uniform texel buffer";
    case DescriptorKind::kStorageTexelBuffer:
      return "storage texel buffer";
  }
  return "?";
}

const char* scalar_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::kI32:
      return "int";
    case ScalarType::kU32:
      return "uint";
    case ScalarType::kF32:
      return "float";
  }
  return "?";
}

std::string PushMember::type_str() const {
  static const char* const vector_prefix[] = {"i", "u", ""};
  std::string t = components == 1 ? std::string(scalar_type_name(scalar))
                                  : std::string(vector_prefix[static_cast<int>(scalar)]) + "vec" +
                                        std::to_string(components);
  if (array_length > 0) t += "[" + std::to_string(array_length) + "]";
  return t;
}

ShaderInterface reflect_compute_shader(std::span<const uint32_t> words,
                                       const std::string& shader_name) {
  return Reader(words, shader_name).read();
}

}  // namespace pvn3d
