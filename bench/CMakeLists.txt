add_executable(pvn3d-bench-ops bench_ops.cpp)
target_link_libraries(pvn3d-bench-ops PRIVATE pvn3d_kernels)
pvn3d_warnings(pvn3d-bench-ops)

add_executable(pvn3d-bench-points bench_points.cpp point_benches.cpp heads_bench.cpp scene_cloud.cpp)
target_link_libraries(pvn3d-bench-points PRIVATE pvn3d)
pvn3d_warnings(pvn3d-bench-points)
