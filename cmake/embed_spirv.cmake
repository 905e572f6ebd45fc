# cmake -DSPV=in.spv -DOUT=out.cpp -DNAME=symbol -P embed_spirv.cmake
# Writes the SPIR-V words of SPV as a C++ array pvn3d_spirv_<NAME> (little-endian words).
file(READ "${SPV}" hex HEX)
string(LENGTH "${hex}" n)
math(EXPR rem "${n} % 8")
if(n EQUAL 0 OR NOT rem EQUAL 0)
  message(FATAL_ERROR "${SPV} is not a whole number of 32-bit words")
endif()
string(REGEX REPLACE "([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])"
       "0x\\4\\3\\2\\1u," words "${hex}")
math(EXPR count "${n} / 8")
file(WRITE "${OUT}"
  "// Generated from ${SPV} by cmake/embed_spirv.cmake. Do not edit.\n"
  "#include <cstddef>\n#include <cstdint>\n"
  "extern const uint32_t pvn3d_spirv_${NAME}[];\n"
  "extern const size_t pvn3d_spirv_${NAME}_words;\n"
  "const uint32_t pvn3d_spirv_${NAME}[] = {${words}};\n"
  "const size_t pvn3d_spirv_${NAME}_words = ${count};\n")
