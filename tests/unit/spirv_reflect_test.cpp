#include "runtime/spirv_reflect.h"

#include <gtest/gtest.h>

#include "kernels/shader_library.h"
#include "runtime/error.h"

namespace pvn3d {
namespace {

ShaderInterface reflect(const char* name) {
  ShaderCode c = kernels::shader_code(name);
  return reflect_compute_shader(c.words, std::string(c.name));
}

TEST(SpirvReflect, GemmTexelInterface) {
  // shaders/gemm_texel.comp: X and W as texel buffers, readonly Bias, writeonly Y; uint M, N, K,
  // Mpad.
  ShaderInterface i = reflect("gemm_texel");
  ASSERT_EQ(i.bindings.size(), 4u);
  EXPECT_EQ(i.bindings[0].kind, DescriptorKind::kUniformTexelBuffer);
  EXPECT_EQ(i.bindings[1].kind, DescriptorKind::kUniformTexelBuffer);
  EXPECT_EQ(i.bindings[2].kind, DescriptorKind::kStorageBuffer);
  EXPECT_EQ(i.bindings[3].kind, DescriptorKind::kStorageBuffer);
  EXPECT_TRUE(i.bindings[0].readable && !i.bindings[0].writable);
  EXPECT_TRUE(i.bindings[2].readable && !i.bindings[2].writable);
  EXPECT_TRUE(!i.bindings[3].readable && i.bindings[3].writable);
  EXPECT_EQ(i.push_constant_bytes, 16u);
  ASSERT_EQ(i.push_members.size(), 4u);
  const char* names[] = {"M", "N", "K", "Mpad"};
  for (uint32_t m = 0; m < 4; ++m) {
    EXPECT_EQ(i.push_members[m].name, names[m]);
    EXPECT_EQ(i.push_members[m].offset, 4 * m);
    EXPECT_EQ(i.push_members[m].type_str(), "uint");
  }
  EXPECT_EQ(i.local_size_spec_id[0], 0);
  EXPECT_EQ(i.local_size_spec_id[1], 1);
  EXPECT_EQ(i.local_size_spec_id[2], -1);
}

TEST(SpirvReflect, GemmTiledHasLiteralLocalSize) {
  ShaderInterface i = reflect("gemm_tiled");
  EXPECT_EQ(i.bindings.size(), 4u);
  EXPECT_EQ(i.local_size, (std::array<uint32_t, 3>{16, 8, 1}));
  EXPECT_EQ(i.local_size_spec_id[0], -1);
}

TEST(SpirvReflect, PushConstantArraysAreSized) {
  // binary: uint count + 3 x uint[4] = 52 bytes.
  const ShaderInterface binary = reflect("binary");
  EXPECT_EQ(binary.push_constant_bytes, 52u);
  ASSERT_EQ(binary.push_members.size(), 4u);
  EXPECT_EQ(binary.push_members[1].type_str(), "uint[4]");
  EXPECT_EQ(binary.push_members[1].offset, 4u);
  EXPECT_EQ(binary.push_members[3].offset, 36u);
  EXPECT_EQ(reflect("relu").push_constant_bytes, 4u);
  EXPECT_EQ(reflect("prelu").push_constant_bytes, 12u);
}

TEST(SpirvReflect, SignedFloatAndVectorMembers) {
  // conv2d: eleven ints; ball_query: uints, vec4 radii, uvec4 counts and offsets, a float.
  const ShaderInterface conv = reflect("conv2d");
  ASSERT_EQ(conv.push_members.size(), 11u);
  EXPECT_EQ(conv.push_members[0].name, "Cin");
  EXPECT_EQ(conv.push_members[0].scalar, ScalarType::kI32);
  const ShaderInterface ball = reflect("ball_query");
  bool saw_vec4 = false, saw_uvec4 = false, saw_float = false;
  for (const PushMember& m : ball.push_members) {
    saw_vec4 |= m.type_str() == "vec4";
    saw_uvec4 |= m.type_str() == "uvec4";
    saw_float |= m.type_str() == "float";
  }
  EXPECT_TRUE(saw_vec4 && saw_uvec4 && saw_float);
}

TEST(SpirvReflect, EveryPushMemberIsNamed) {
  // The dispatch check compares names; a shader compiled without debug names would defeat it.
  for (std::string_view name : kernels::shader_names())
    for (const PushMember& m : reflect(std::string(name).c_str()).push_members)
      EXPECT_FALSE(m.name.empty()) << name << " member at byte " << m.offset;
}

TEST(SpirvReflect, EveryEmbeddedShaderReflects) {
  for (std::string_view name : kernels::shader_names()) {
    EXPECT_NO_THROW(reflect(std::string(name).c_str())) << name;
  }
}

TEST(SpirvReflect, MalformedModulesAreRefusedNamingTheShader) {
  std::vector<uint32_t> junk = {1, 2, 3, 4, 5, 6};
  try {
    reflect_compute_shader(junk, "junk");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'junk'"), std::string::npos);
  }
  ShaderCode c = kernels::shader_code("relu");
  std::vector<uint32_t> cut(c.words.begin(), c.words.begin() + c.words.size() / 2);
  cut.push_back(0xffff0001u);  // an instruction claiming 65535 words
  EXPECT_THROW(reflect_compute_shader(cut, "cut"), Error);
}

TEST(SpirvReflect, UnknownShaderNameIsAnError) {
  EXPECT_THROW(kernels::shader_code("no_such_shader"), Error);
}

}  // namespace
}  // namespace pvn3d
