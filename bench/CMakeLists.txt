add_executable(pvn3d-bench-ops bench_ops.cpp conv2d_bench.cpp)
target_link_libraries(pvn3d-bench-ops PRIVATE pvn3d_kernels)
pvn3d_warnings(pvn3d-bench-ops)

add_executable(pvn3d-bench-rgb bench_rgb.cpp)
target_link_libraries(pvn3d-bench-rgb PRIVATE pvn3d)
pvn3d_warnings(pvn3d-bench-rgb)
