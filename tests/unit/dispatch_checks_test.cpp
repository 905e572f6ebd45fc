// The dispatch checks (runtime/dispatch_checks.h) against hand-made shader interfaces: each rule
// accepts the matching declaration and refuses, by name, the ways a hand-copied struct or a
// binding declaration drifts from the shader.
#include "runtime/dispatch_checks.h"

#include <gtest/gtest.h>

#include "runtime/error.h"
#include "runtime/push_constants.h"

namespace pvn3d {
namespace {

// What a shader `layout(push_constant) uniform Push { int Cin; float radius; uint shape[4];
// uvec4 counts; } p;` reflects to (std430: the uvec4 at byte 32).
ShaderInterface shader() {
  ShaderInterface s;
  s.push_members = {{"Cin", 0, ScalarType::kI32, 1, 0},
                    {"radius", 4, ScalarType::kF32, 1, 0},
                    {"shape", 8, ScalarType::kU32, 1, 4},
                    {"counts", 32, ScalarType::kU32, 4, 0}};
  s.push_constant_bytes = 48;
  return s;
}

struct Matching {
  int32_t cin;
  float radius;
  std::array<uint32_t, 4> shape;
  Vec4<uint32_t> counts;
  PVN3D_PUSH_FIELDS(Matching, cin, radius, shape, counts)
};

struct WrongType {
  int32_t cin;
  int32_t radius;  // the shader's is a float
  std::array<uint32_t, 4> shape;
  Vec4<uint32_t> counts;
  PVN3D_PUSH_FIELDS(WrongType, cin, radius, shape, counts)
};

struct WrongName {
  int32_t cin;
  float r;
  std::array<uint32_t, 4> shape;
  Vec4<uint32_t> counts;
  PVN3D_PUSH_FIELDS(WrongName, cin, r, shape, counts)
};

struct Swapped {
  float radius;
  int32_t cin;
  std::array<uint32_t, 4> shape;
  Vec4<uint32_t> counts;
  PVN3D_PUSH_FIELDS(Swapped, radius, cin, shape, counts)
};

struct ArrayForVector {
  int32_t cin;
  float radius;
  std::array<uint32_t, 4> shape;
  std::array<uint32_t, 4> counts;  // 4-byte aligned: lands at byte 24, and is no uvec4
  PVN3D_PUSH_FIELDS(ArrayForVector, cin, radius, shape, counts)
};

struct Short {
  int32_t cin;
  float radius;
  std::array<uint32_t, 4> shape;
  PVN3D_PUSH_FIELDS(Short, cin, radius, shape)
};

struct UnlistedMember {
  int32_t cin;
  float radius;
  std::array<uint32_t, 4> shape;
  Vec4<uint32_t> counts;
  Vec4<uint32_t> forgotten;  // in the struct, not in PVN3D_PUSH_FIELDS
  PVN3D_PUSH_FIELDS(UnlistedMember, cin, radius, shape, counts)
};

template <typename Push>
void check(const ShaderInterface& s) {
  check_push_constants("test_shader", s, sizeof(Push), Push::push_fields());
}

std::string error_of(void (*f)(const ShaderInterface&)) {
  try {
    f(shader());
  } catch (const GraphError& e) {
    return e.what();
  }
  return "";
}

TEST(DispatchChecks, PushMembersMatchingTheShaderPass) {
  EXPECT_NO_THROW(check<Matching>(shader()));
  // Names are compared ignoring case (GLSL's Cin is C++'s cin), nothing else is.
  EXPECT_EQ(Matching::push_fields()[0].name, "cin");
}

TEST(DispatchChecks, PushMembersThatDriftAreRefusedByName) {
  const std::string type = error_of(&check<WrongType>);
  EXPECT_NE(type.find("test_shader"), std::string::npos) << type;
  EXPECT_NE(type.find("'radius' (float at byte 4) in the shader but 'radius' (int at byte 4)"),
            std::string::npos)
      << type;
  EXPECT_NE(error_of(&check<WrongName>).find("'r' (float"), std::string::npos);
  EXPECT_NE(error_of(&check<Swapped>).find("member 0"), std::string::npos);
  EXPECT_NE(error_of(&check<ArrayForVector>).find("'counts' (uvec4 at byte 32) in the shader"),
            std::string::npos);
  EXPECT_NE(error_of(&check<Short>).find("the op lacks 'counts'"), std::string::npos);
  EXPECT_NE(error_of(&check<UnlistedMember>).find("missing from PVN3D_PUSH_FIELDS"),
            std::string::npos);
}

TEST(DispatchChecks, AShaderWithoutPushConstantsTakesNoPush) {
  ShaderInterface none;
  EXPECT_NO_THROW(check_push_constants("s", none, 0, NoPush::push_fields()));
  EXPECT_THROW(check_push_constants("s", none, sizeof(Matching), Matching::push_fields()),
               GraphError);
}

Binding binding(DescriptorKind kind, Access access) {
  Binding b;
  b.kind = kind;
  b.access = access;
  return b;
}

TEST(DispatchChecks, BindingAccessMustBeTheShadersOwn) {
  const BindingInfo readonly{DescriptorKind::kStorageBuffer, true, false};
  const BindingInfo writeonly{DescriptorKind::kStorageBuffer, false, true};
  const BindingInfo both{DescriptorKind::kStorageBuffer, true, true};
  const BindingInfo texel{DescriptorKind::kUniformTexelBuffer, true, false};
  const auto ok = [](const BindingInfo& d, const Binding& b) { check_binding("s", 0, d, b, "t"); };
  EXPECT_NO_THROW(ok(readonly, binding(DescriptorKind::kStorageBuffer, Access::kRead)));
  EXPECT_NO_THROW(ok(writeonly, binding(DescriptorKind::kStorageBuffer, Access::kWrite)));
  EXPECT_NO_THROW(ok(both, binding(DescriptorKind::kStorageBuffer, Access::kReadWrite)));
  EXPECT_NO_THROW(ok(texel, binding(DescriptorKind::kUniformTexelBuffer, Access::kRead)));
  // A binding declared read that the shader may write would hide a write from the hazard
  // tracker; the message says how to fix either side.
  try {
    ok(both, binding(DescriptorKind::kStorageBuffer, Access::kRead));
    FAIL() << "read of a read-write binding accepted";
  } catch (const GraphError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("binding 0 ('t')"), std::string::npos) << m;
    EXPECT_NE(m.find("declares read access but the shader's declaration allows read-write"),
              std::string::npos)
        << m;
  }
  EXPECT_THROW(ok(readonly, binding(DescriptorKind::kStorageBuffer, Access::kWrite)), GraphError);
  EXPECT_THROW(ok(writeonly, binding(DescriptorKind::kStorageBuffer, Access::kReadWrite)),
               GraphError);
  EXPECT_THROW(ok(texel, binding(DescriptorKind::kStorageBuffer, Access::kRead)), GraphError);
}

}  // namespace
}  // namespace pvn3d
