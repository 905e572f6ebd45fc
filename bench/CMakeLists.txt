add_executable(pvn3d-bench-ops bench_ops.cpp)
target_link_libraries(pvn3d-bench-ops PRIVATE pvn3d_kernels)
pvn3d_warnings(pvn3d-bench-ops)

add_executable(pvn3d-bench-pose bench_pose.cpp)
target_link_libraries(pvn3d-bench-pose PRIVATE pvn3d)
pvn3d_warnings(pvn3d-bench-pose)
