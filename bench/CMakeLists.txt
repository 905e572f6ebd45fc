add_executable(pvn3d-bench-ops bench_ops.cpp conv2d_bench.cpp)
target_link_libraries(pvn3d-bench-ops PRIVATE pvn3d_internal pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench-ops)

add_executable(pvn3d-bench-rgb bench_rgb.cpp)
target_link_libraries(pvn3d-bench-rgb PRIVATE pvn3d_internal pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench-rgb)
add_executable(pvn3d-bench-points bench_points.cpp point_benches.cpp heads_bench.cpp scene_cloud.cpp)
target_link_libraries(pvn3d-bench-points PRIVATE pvn3d_internal pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench-points)
add_executable(pvn3d-bench-pose bench_pose.cpp synthetic_frame.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/real_depth_scene.cpp)
target_link_libraries(pvn3d-bench-pose PRIVATE pvn3d_internal pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench-pose)
# The whole estimator frame by frame. Every bench tool parses its options like pvn3d does
# (host/cli/cli_options.h).
add_executable(pvn3d-bench bench_network.cpp throughput.cpp first_pose.cpp synthetic_frame.cpp)
target_link_libraries(pvn3d-bench PRIVATE pvn3d_internal pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench)
# The tracker frame by frame on a rendered video sequence, and its recovery after an occlusion.
add_executable(pvn3d-bench-track bench_track.cpp)
target_link_libraries(pvn3d-bench-track PRIVATE pvn3d pvn3d_cli_options)
pvn3d_warnings(pvn3d-bench-track)
