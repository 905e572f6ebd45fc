// An input or output file that cannot be used: missing, not a regular file, unreadable, malformed,
// or a place that cannot be written. The message starts with the path ("PATH: what is wrong"), and
// path() gives it back to callers that need it (the CLI names the option it came from).
#pragma once

#include <string>

#include "runtime/error.h"

namespace pvn3d {

class FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& problem)
      : Error(path + ": " + problem), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace pvn3d
