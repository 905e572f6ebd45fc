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
    set(variants "${name}|")
    # Shaders that store features through shaders/include/precision.glsl also build as
    # <name>_fp16 (fp16 storage, fp32 arithmetic).
    file(STRINGS "${src}" fp16_marker REGEX "^// pvn3d: fp16 variant$")
    if(fp16_marker)
      list(APPEND variants "${name}_fp16|-DPVN3D_FP16")
    endif()
    foreach(variant IN LISTS variants)
      string(REPLACE "|" ";" parts "${variant}")
      list(GET parts 0 vname)
      list(LENGTH parts nparts)
      set(defines "")
      if(nparts GREATER 1)
        list(GET parts 1 defines)
      endif()
      set(spv "${out_dir}/${vname}.spv")
      set(cpp "${out_dir}/${vname}.spv.cpp")
      add_custom_command(
        OUTPUT "${spv}"
        COMMAND "${PVN3D_GLSLANG}" --target-env vulkan1.2 -I${shader_dir}/include ${defines}
                --depfile "${spv}.d" -o "${spv}" "${src}"
        DEPENDS "${src}"
        DEPFILE "${spv}.d"
        COMMENT "glslang ${vname}.comp"
        VERBATIM)
      add_custom_command(
        OUTPUT "${cpp}"
        COMMAND "${CMAKE_COMMAND}" -DSPV=${spv} -DOUT=${cpp} -DNAME=${vname}
                -P "${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake"
        DEPENDS "${spv}" "${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake"
        COMMENT "embed ${vname}.spv"
        VERBATIM)
      list(APPEND generated "${cpp}")
      string(APPEND decls "extern const uint32_t pvn3d_spirv_${vname}[];\nextern const size_t pvn3d_spirv_${vname}_words;\n")
      string(APPEND refs "const ShaderRef ${vname}{\"${vname}\", pvn3d_spirv_${vname}, &pvn3d_spirv_${vname}_words};\n")
      string(APPEND ids "extern const ShaderRef ${vname};\n")
      string(APPEND entries "    &shaders::${vname},\n")
    endforeach()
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
