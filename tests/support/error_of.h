// The message of the exception `f` throws, or "(accepted)" when it throws none: tests of bad
// input assert on what the user reads.
#pragma once

#include <exception>
#include <functional>
#include <string>

namespace pvn3d::test {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace pvn3d::test
