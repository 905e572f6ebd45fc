// What the C API's translation units share (host/capi): the handles' contents, and the
// mapping of C++ exceptions to statuses and this thread's last-error message.
#pragma once

#include <array>
#include <cstddef>
#include <new>
#include <stdexcept>
#include <string>

#include "pvn3d/pose_estimator.h"
#include "pvn3d/pvn3d.h"

struct pvn3d_estimator {
  pvn3d::PoseEstimator estimator;
};

struct pvn3d_result {
  pvn3d::FrameResult result;
};

namespace pvn3d::capi {

// One per thread for the whole library (pvn3d_last_error).
inline thread_local std::string last_error;

inline pvn3d_status fail(pvn3d_status status, const std::string& message) {
  last_error = message;
  return status;
}

// Runs `f`, mapping each exception to its status (the most specific class first).
template <typename F>
pvn3d_status guarded(F&& f) {
  try {
    f();
    return PVN3D_OK;
  } catch (const std::invalid_argument& e) {
    return fail(PVN3D_ERROR_INVALID_ARGUMENT, e.what());
  } catch (const pvn3d::ModelError& e) {
    return fail(PVN3D_ERROR_MODEL, e.what());
  } catch (const pvn3d::FileError& e) {
    return fail(PVN3D_ERROR_FILE, e.what());
  } catch (const pvn3d::VulkanError& e) {
    return fail(PVN3D_ERROR_VULKAN, e.what());
  } catch (const pvn3d::GraphError& e) {
    return fail(PVN3D_ERROR_GRAPH, e.what());
  } catch (const pvn3d::StateError& e) {
    return fail(PVN3D_ERROR_STATE, e.what());
  } catch (const std::bad_alloc&) {
    return fail(PVN3D_ERROR_OUT_OF_MEMORY, "out of host memory");
  } catch (const std::exception& e) {
    return fail(PVN3D_ERROR_INTERNAL, e.what());
  } catch (...) {
    return fail(PVN3D_ERROR_INTERNAL, "an unknown exception");
  }
}

// Throws std::invalid_argument naming the NULL argument of `function`.
inline void require(const void* p, const char* function, const char* argument) {
  if (p == nullptr)
    throw std::invalid_argument(std::string(function) + ": " + argument + " is NULL");
}

// Throws std::invalid_argument unless `index` is below the result's `count` objects.
inline void require_index(size_t index, size_t count, const char* function) {
  if (index >= count)
    throw std::invalid_argument(std::string(function) + ": index " + std::to_string(index) +
                                " is not below the result's " + std::to_string(count) + " objects");
}

// A pose of the C++ API into the C structs' row-major rotation[9] and translation[3].
inline void copy_pose(const std::array<std::array<double, 3>, 3>& rotation,
                      const std::array<double, 3>& translation, double* rotation9,
                      double* translation3) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      rotation9[3 * i + j] = rotation[i][j];
    translation3[i] = translation[i];
  }
}

}  // namespace pvn3d::capi
