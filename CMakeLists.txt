cmake_minimum_required(VERSION 3.25)
project(pvn3d_vk VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PVN3D_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PVN3D_BUILD_BENCH "Build the benchmark tools" ON)
option(PVN3D_BUILD_CLI "Build the pvn3d command-line tool" ON)
option(PVN3D_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
# BUILD_SHARED_LIBS (CMake's own option, OFF by default) makes libpvn3d a shared library.
option(BUILD_SHARED_LIBS "Build libpvn3d as a shared library (static by default)" OFF)
set(PVN3D_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(PVN3D_SANITIZE)
  add_compile_options(-fsanitize=${PVN3D_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PVN3D_SANITIZE})
endif()
# The Python module: off by default in sanitizer and fuzzer builds, whose instrumented extension
# Debian's uninstrumented python3 cannot load.
if(PVN3D_SANITIZE OR PVN3D_BUILD_FUZZERS)
  set(pvn3d_python_default OFF)
else()
  set(pvn3d_python_default ON)
endif()
option(PVN3D_BUILD_PYTHON "Build the Python module pvn3d (pybind11-dev, python3-dev)"
       ${pvn3d_python_default})
if(PVN3D_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PVN3D_BUILD_FUZZERS needs clang (CXX=clang++); install clang and libclang-rt-14-dev")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link the libFuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# --- dependencies (Debian packages; scripts/setup.sh installs them) ---------------------------
macro(pvn3d_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "${what} not found: install the Debian package ${package} (scripts/setup.sh)")
  endif()
endmacro()

# Headers only: the loader is opened at run time (runtime/vulkan_api.cpp).
find_package(Vulkan QUIET)
pvn3d_require(Vulkan_INCLUDE_DIR "Vulkan headers" libvulkan-dev)
find_program(PVN3D_GLSLANG glslangValidator)
pvn3d_require(PVN3D_GLSLANG "glslangValidator" glslang-tools)
find_package(Eigen3 3.3 QUIET NO_MODULE)
pvn3d_require(Eigen3_FOUND "Eigen3" libeigen3-dev)
find_package(nlohmann_json 3 QUIET)
pvn3d_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)
find_package(PkgConfig QUIET)
pvn3d_require(PKG_CONFIG_FOUND "pkg-config" pkg-config)
pkg_check_modules(STB QUIET stb)
pvn3d_require(STB_FOUND "stb" libstb-dev)
find_package(Threads REQUIRED)
if(PVN3D_BUILD_CLI)
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
  pvn3d_require(OpenCV_FOUND "OpenCV" libopencv-dev)
endif()
if(PVN3D_BUILD_CLI OR PVN3D_BUILD_BENCH)
  # The option parser of pvn3d and the bench tools (header-only).
  find_package(CLI11 2 CONFIG QUIET)
  pvn3d_require(CLI11_FOUND "CLI11" libcli11-dev)
endif()
if(PVN3D_BUILD_TESTS)
  find_package(GTest QUIET)
  pvn3d_require(GTest_FOUND "GoogleTest" libgtest-dev)
endif()

# Our own code compiles warning-free; third-party headers are included as system headers.
function(pvn3d_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  # GCC 12 reports -Wrestrict inside libstdc++ for `"literal" + std::string` at -O2 and above, a
  # known false positive (GCC bug 105651, fixed in GCC 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

# --- the library: runtime <- kernels <- host (dependencies point one way) -----------------------
# Each layer is an object library; together they make the one library an app links, libpvn3d
# (static by default, shared with BUILD_SHARED_LIBS=ON), whose public headers are include/pvn3d/.
# Every object is position-independent and compiled with hidden symbols: the same objects make the
# static archive, the shared library (which exports only what PVN3D_API marks) and the Python
# module.
function(pvn3d_library_objects target)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()

# pvn3d/version.h, generated from the project version.
set(PVN3D_GENERATED_INCLUDE "${PROJECT_BINARY_DIR}/generated/include")
configure_file(cmake/version.h.in "${PVN3D_GENERATED_INCLUDE}/pvn3d/version.h" @ONLY)

# What compiling the library's own sources (and the in-tree tools that use its internals) needs.
add_library(pvn3d_usage INTERFACE)
# (generated/: kernels/shaders.h of cmake/shaders.cmake.)
target_include_directories(pvn3d_usage INTERFACE "${PROJECT_SOURCE_DIR}"
                           "${PROJECT_SOURCE_DIR}/include" "${PVN3D_GENERATED_INCLUDE}"
                           "${PROJECT_BINARY_DIR}/generated")
target_include_directories(pvn3d_usage SYSTEM INTERFACE "${Vulkan_INCLUDE_DIR}")
target_link_libraries(pvn3d_usage INTERFACE Threads::Threads ${CMAKE_DL_LIBS} Eigen3::Eigen
                      nlohmann_json::nlohmann_json)

file(GLOB runtime_sources CONFIGURE_DEPENDS runtime/*.cpp)
add_library(pvn3d_runtime OBJECT ${runtime_sources})
target_link_libraries(pvn3d_runtime PUBLIC pvn3d_usage)
pvn3d_library_objects(pvn3d_runtime)
pvn3d_warnings(pvn3d_runtime)

include(cmake/shaders.cmake)
pvn3d_add_shader_library(pvn3d_shaders "${PROJECT_SOURCE_DIR}/shaders")

file(GLOB kernel_sources CONFIGURE_DEPENDS kernels/*.cpp)
add_library(pvn3d_kernels OBJECT ${kernel_sources})
target_link_libraries(pvn3d_kernels PUBLIC pvn3d_usage)
pvn3d_library_objects(pvn3d_kernels)
pvn3d_warnings(pvn3d_kernels)

file(GLOB_RECURSE host_sources CONFIGURE_DEPENDS host/*.cpp)
list(FILTER host_sources EXCLUDE REGEX "/host/cli/")
add_library(pvn3d_host OBJECT ${host_sources})
target_link_libraries(pvn3d_host PUBLIC pvn3d_usage)
pvn3d_library_objects(pvn3d_host)
pvn3d_warnings(pvn3d_host)

set(pvn3d_objects $<TARGET_OBJECTS:pvn3d_runtime> $<TARGET_OBJECTS:pvn3d_shaders>
    $<TARGET_OBJECTS:pvn3d_kernels> $<TARGET_OBJECTS:pvn3d_host>)
add_library(pvn3d ${pvn3d_objects})
add_library(pvn3d::pvn3d ALIAS pvn3d)
target_include_directories(pvn3d PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
                           "$<BUILD_INTERFACE:${PVN3D_GENERATED_INCLUDE}>")
# The loader is opened at run time (dlopen), the rest is header-only: threads and libdl are all a
# static libpvn3d adds to an app's link line.
target_link_libraries(pvn3d PRIVATE Threads::Threads ${CMAKE_DL_LIBS})
# Pre-1.0, a minor release may change the ABI: the SONAME carries major and minor.
set_target_properties(pvn3d PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# A shared libpvn3d: nothing undefined left for the app to provide, and only the API exported
# (cmake/pvn3d.map).
function(pvn3d_shared_library_options target)
  target_link_options(${target} PRIVATE "LINKER:--no-undefined"
                      "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/pvn3d.map")
  set_target_properties(${target} PROPERTIES LINK_DEPENDS "${PROJECT_SOURCE_DIR}/cmake/pvn3d.map")
endfunction()
if(BUILD_SHARED_LIBS)
  pvn3d_shared_library_options(pvn3d)
endif()

# What the in-tree tools (CLI, benches, tests, fuzzers) link: the library and its internal
# headers. A shared libpvn3d hides its internals, so they get a static archive of the same
# objects instead.
if(BUILD_SHARED_LIBS)
  add_library(pvn3d_internal STATIC ${pvn3d_objects})
  target_link_libraries(pvn3d_internal PUBLIC pvn3d_usage)
else()
  add_library(pvn3d_internal INTERFACE)
  target_link_libraries(pvn3d_internal INTERFACE pvn3d pvn3d_usage)
endif()

include(cmake/install.cmake)

if(PVN3D_BUILD_CLI OR PVN3D_BUILD_BENCH)
  # Option parsing and messages shared by pvn3d and every bench tool (host/cli/cli_options.h).
  add_library(pvn3d_cli_options STATIC host/cli/cli_options.cpp)
  target_link_libraries(pvn3d_cli_options PUBLIC pvn3d_internal CLI11::CLI11)
  pvn3d_warnings(pvn3d_cli_options)
endif()

if(PVN3D_BUILD_CLI)
  file(GLOB_RECURSE cli_sources CONFIGURE_DEPENDS host/cli/*.cpp)
  list(FILTER cli_sources EXCLUDE REGEX "/host/cli/cli_options.cpp$")
  add_executable(pvn3d_cli ${cli_sources})
  set_target_properties(pvn3d_cli PROPERTIES OUTPUT_NAME pvn3d)
  # OpenCV only here (the overlay drawing): the library and the tests do not need it.
  target_link_libraries(pvn3d_cli PRIVATE pvn3d_internal pvn3d_cli_options ${OpenCV_LIBS})
  target_include_directories(pvn3d_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  pvn3d_warnings(pvn3d_cli)
endif()

if(PVN3D_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(PVN3D_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(PVN3D_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(PVN3D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
