# Installing libpvn3d the way CMake and pkg-config users expect (README, "Using pvn3d in an app"):
#   include/pvn3d/*.h                   the public headers (they need nothing but the C++ standard
#                                       library; vulkan_interop.h also <vulkan/vulkan.h>)
#   lib/libpvn3d.a or libpvn3d.so.0.2   static by default, shared with BUILD_SHARED_LIBS=ON
#   lib/cmake/pvn3d/                    pvn3dConfig.cmake + version: find_package(pvn3d 0.2) gives
#                                       the target pvn3d::pvn3d with its dependencies
#   lib/pkgconfig/pvn3d.pc              for other build systems
# and `cpack -G DEB` packs the same into a Debian package.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(pvn3d PROPERTIES EXPORT_NAME pvn3d)
target_include_directories(pvn3d PUBLIC "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
install(TARGETS pvn3d EXPORT pvn3dTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Development
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
file(GLOB pvn3d_public_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/pvn3d/*.h")
install(FILES ${pvn3d_public_headers} "${PVN3D_GENERATED_INCLUDE}/pvn3d/version.h"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pvn3d)

set(pvn3d_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/pvn3d)
install(EXPORT pvn3dTargets NAMESPACE pvn3d:: DESTINATION ${pvn3d_cmake_dir})
configure_package_config_file(cmake/pvn3dConfig.cmake.in
                              "${PROJECT_BINARY_DIR}/package/pvn3dConfig.cmake"
                              INSTALL_DESTINATION ${pvn3d_cmake_dir})
# Before 1.0 a minor release may change the API: 0.2.x satisfies find_package(pvn3d 0.2), 0.3
# does not.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/package/pvn3dConfigVersion.cmake"
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/package/pvn3dConfig.cmake"
        "${PROJECT_BINARY_DIR}/package/pvn3dConfigVersion.cmake" DESTINATION ${pvn3d_cmake_dir})

# pkg-config: a static libpvn3d also needs the threads and dl libraries (--static).
file(RELATIVE_PATH pvn3d_pc_to_prefix "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
set(pvn3d_dl_flag "")
if(CMAKE_DL_LIBS)
  set(pvn3d_dl_flag "-l${CMAKE_DL_LIBS}")
endif()
configure_file(cmake/pvn3d.pc.in "${PROJECT_BINARY_DIR}/package/pvn3d.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/package/pvn3d.pc"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The Debian package: the library, headers and CMake / pkg-config files in one (libpvn3d-dev).
# Vulkan is opened at run time: the loader is a dependency, a driver (lavapipe on machines
# without a GPU) a recommendation.
set(CPACK_PACKAGE_NAME libpvn3d-dev)
set(CPACK_PACKAGE_VENDOR "pvn3d-vk")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "PVN3D 6DoF pose estimation on Vulkan compute shaders (library and headers)")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "pvn3d-vk maintainers <pvn3d-vk@localhost>")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libvulkan1, libstdc++6")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "mesa-vulkan-drivers, libvulkan-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
include(CPack)

# The static build also links a shared libpvn3d from the same objects, on request only
# (`cmake --build build --target pvn3d_shared_check`, into build/shared-check/): scripts/package.sh
# checks its SONAME and that it exports nothing but the API without a second build of the
# library. (-DBUILD_SHARED_LIBS=ON builds and installs the shared library itself.)
if(NOT BUILD_SHARED_LIBS)
  add_library(pvn3d_shared_check SHARED EXCLUDE_FROM_ALL ${pvn3d_objects})
  set_target_properties(pvn3d_shared_check PROPERTIES OUTPUT_NAME pvn3d
                        LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/shared-check"
                        VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_link_libraries(pvn3d_shared_check PRIVATE Threads::Threads ${CMAKE_DL_LIBS})
  pvn3d_shared_library_options(pvn3d_shared_check)
endif()
