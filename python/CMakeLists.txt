# The Python module `pvn3d` (pvn3d_module.cpp, tracker_binding.cpp) for Debian's /usr/bin/python3, built into
# build/python/ (PYTHONPATH=build/python python3 -c "import pvn3d"); python/tests/ has its
# pytest tests, run by ctest (python.module).
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE)
  # Not the first python3 on PATH: the tests and tools use Debian's (numpy, pytest, torch).
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
pvn3d_require(Python_FOUND "Python headers" python3-dev)
find_package(pybind11 2.6 CONFIG QUIET)
pvn3d_require(pybind11_FOUND "pybind11" pybind11-dev)

# NO_EXTRAS: no link-time optimisation (it would recompile libpvn3d's objects at link time).
pybind11_add_module(pvn3d_python MODULE NO_EXTRAS pvn3d_module.cpp tracker_binding.cpp)
set_target_properties(pvn3d_python PROPERTIES OUTPUT_NAME pvn3d
                      LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python"
                      CXX_VISIBILITY_PRESET hidden)
target_link_libraries(pvn3d_python PRIVATE pvn3d)
pvn3d_warnings(pvn3d_python)
