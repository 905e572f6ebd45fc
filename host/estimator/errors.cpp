// The public error types that host/ throws (include/pvn3d/error.h; runtime/error.cpp has the
// runtime's). Out of line, so that each class has one typeinfo, exported from a shared libpvn3d.
#include "pvn3d/error.h"

namespace pvn3d {

FileError::FileError(const std::string& path, const std::string& problem)
    : Error(path + ": " + problem), path_(path) {}
FileError::~FileError() = default;
ModelError::ModelError(const std::string& message) : Error(message) {}
ModelError::~ModelError() = default;
StateError::StateError(const std::string& message) : Error(message) {}
StateError::~StateError() = default;

}  // namespace pvn3d
