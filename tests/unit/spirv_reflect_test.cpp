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
  ShaderInterface i = reflect("gemm_texel");
  ASSERT_EQ(i.bindings.size(), 4u);
  EXPECT_EQ(i.bindings[0], DescriptorKind::kUniformTexelBuffer);
  EXPECT_EQ(i.bindings[1], DescriptorKind::kUniformTexelBuffer);
  EXPECT_EQ(i.bindings[2], DescriptorKind::kStorageBuffer);
  EXPECT_EQ(i.bindings[3], DescriptorKind::kStorageBuffer);
  EXPECT_EQ(i.push_constant_bytes, 16u);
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
  EXPECT_EQ(reflect("binary").push_constant_bytes, 52u);
  EXPECT_EQ(reflect("relu").push_constant_bytes, 4u);
  EXPECT_EQ(reflect("prelu").push_constant_bytes, 12u);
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
