// Golden data written by tools/make_golden.py (tests/data/golden_tiny/README.md): a model file
// and a safetensors file of inputs, outputs and intermediates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "host/safetensors.h"

namespace pvn3d::test {

// tests/data/<name> of the source tree, or $PVN3D_TEST_DATA/<name> (binaries copied elsewhere).
std::filesystem::path test_data_dir(const std::string& name);

class GoldenTensors {
 public:
  explicit GoldenTensors(const std::filesystem::path& file);
  bool has(const std::string& name) const { return st_.find(name) != nullptr; }
  const SafetensorsTensor& at(const std::string& name) const;
  std::vector<float> f32(const std::string& name) const { return at(name).to_f32(); }
  std::vector<int32_t> i32(const std::string& name) const;

 private:
  std::vector<std::byte> bytes_;
  SafetensorsFile st_;
};

}  // namespace pvn3d::test
