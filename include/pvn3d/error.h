// The errors pvn3d throws. Every one is a pvn3d::Error (a std::runtime_error) whose message names
// the input, file, call or node at fault and what is wrong with it; catch pvn3d::Error for all of
// them, or a subclass for one kind. Arguments that break a documented rule (an image of the wrong
// size, a negative option, an unknown ticket) throw std::invalid_argument instead.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "pvn3d/api.h"

namespace pvn3d {

class PVN3D_API Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  ~Error() override;
};

// A Vulkan call failed: no loader or driver, out of device memory, the device lost, or a
// submission that did not finish within EstimatorOptions::device_timeout_ms. result() is the
// VkResult (VK_TIMEOUT = 2, VK_ERROR_DEVICE_LOST = -4, ...).
class PVN3D_API VulkanError : public Error {
 public:
  VulkanError(int32_t result, const std::string& message);
  ~VulkanError() override;
  int32_t result() const { return result_; }

 private:
  int32_t result_;
};

// A computation graph that cannot run on this device: shapes that do not fit, a limit of the
// device exceeded (storage range, workgroup count, loop budget). The message names the node.
class PVN3D_API GraphError : public Error {
 public:
  explicit GraphError(const std::string& message);
  ~GraphError() override;
};

// A file that cannot be used: missing, not a regular file, unreadable, malformed, or a place that
// cannot be written. The message starts with the path ("PATH: what is wrong"); path() gives it
// back.
class PVN3D_API FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& problem);
  ~FileError() override;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A model file (.pvn3d) that is missing or malformed; the message names the file and the tensor
// or metadata field at fault.
class PVN3D_API ModelError : public Error {
 public:
  explicit ModelError(const std::string& message);
  ~ModelError() override;
};

// An object that cannot be used any more: a PoseEstimator that was moved from, or one whose
// device failed earlier (the message quotes that first error). Make a new estimator.
class PVN3D_API StateError : public Error {
 public:
  explicit StateError(const std::string& message);
  ~StateError() override;
};

}  // namespace pvn3d
