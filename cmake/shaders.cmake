# Compiles every shaders/*.comp to SPIR-V with glslangValidator and embeds the words in an object
# library (part of libpvn3d), with a registry (kernels/shader_library.h) that finds them by file
# name and one constant per shader in the generated header kernels/shaders.h (`shaders::conv2d`), so that a
# kernel names its shader in a way the compiler checks. A shader that does not compile fails the
# build with glslang's message.
function(pvn3d_add_shader_library target shader_dir)
  file(GLOB shader_sources CONFIGURE_DEPENDS "${shader_dir}/*.comp")
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/shaders")
  file(MAKE_DIRECTORY "${out_dir}")
  set(generated "")
  set(decls "")
  set(refs "")
  set(ids "")
  set(entries "")
  foreach(src IN LISTS shader_sources)
    get_filename_component(name "${src}" NAME_WE)
    set(spv "${out_dir}/${name}.spv")
    set(cpp "${out_dir}/${name}.spv.cpp")
    add_custom_command(
      OUTPUT "${spv}"
      COMMAND "${PVN3D_GLSLANG}" --target-env vulkan1.2 -I${shader_dir}/include
              --depfile "${spv}.d" -o "${spv}" "${src}"
      DEPENDS "${src}"
      DEPFILE "${spv}.d"
      COMMENT "glslang ${name}.comp"
      VERBATIM)
    add_custom_command(
      OUTPUT "${cpp}"
      COMMAND "${CMAKE_COMMAND}" -DSPV=${spv} -DOUT=${cpp} -DNAME=${name}
              -P "${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake"
      DEPENDS "${spv}" "${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake"
      COMMENT "embed ${name}.spv"
      VERBATIM)
    list(APPEND generated "${cpp}")
    string(APPEND decls "extern const uint32_t pvn3d_spirv_${name}[];\nextern const size_t pvn3d_spirv_${name}_words;\n")
    string(APPEND refs "const ShaderRef ${name}{\"${name}\", pvn3d_spirv_${name}, &pvn3d_spirv_${name}_words};\n")
    string(APPEND ids "extern const ShaderRef ${name};\n")
    string(APPEND entries "    &shaders::${name},\n")
  endforeach()

  set(registry "${out_dir}/shader_library.cpp")
  configure_file("${PROJECT_SOURCE_DIR}/cmake/shader_library.cpp.in" "${registry}" @ONLY)
  set(header_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  configure_file("${PROJECT_SOURCE_DIR}/cmake/shaders.h.in" "${header_dir}/kernels/shaders.h" @ONLY)
  # Objects of the one pvn3d library (CMakeLists.txt), built like the rest of it.
  add_library(${target} OBJECT ${generated} "${registry}")
  target_include_directories(${target} PRIVATE "${header_dir}")
  # kernels/shaders.h is found through pvn3d_usage (CMakeLists.txt: generated/).
  target_link_libraries(${target} PRIVATE pvn3d_usage)
  pvn3d_library_objects(${target})
endfunction()
