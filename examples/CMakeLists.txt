# An application of its own that uses an installed pvn3d, as an app developer's project would:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=<where pvn3d is installed>
#   cmake --build build/examples
#   build/examples/estimate_scene models/compact.pvn3d models/sample_scene/test/000000/rgb/000000.png \
#       models/sample_scene/test/000000/depth/000000.png models/sample_scene/camera.json \
#       models/sample_scene/test/000000/scene_gt.json
# (scripts/example-app.sh does all of it; CI runs it.) It reads the images with stb_image and the
# camera with nlohmann-json, as pvn3d itself does, and needs nothing else.
cmake_minimum_required(VERSION 3.25)
project(pvn3d_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(pvn3d 0.2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED stb)

add_executable(estimate_scene estimate_scene.cpp)
target_link_libraries(estimate_scene PRIVATE pvn3d::pvn3d nlohmann_json::nlohmann_json)
target_include_directories(estimate_scene SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
# pvn3d's public headers must be warning-free in an app's build too.
target_compile_options(estimate_scene PRIVATE -Wall -Wextra -Werror)
