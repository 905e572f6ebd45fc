#include "tests/support/golden.h"

#include <cstdlib>
#include <stdexcept>

namespace pvn3d::test {

std::filesystem::path test_data_dir(const std::string& name) {
  if (const char* env = std::getenv("PVN3D_TEST_DATA")) return std::filesystem::path(env) / name;
  return std::filesystem::path(PVN3D_SOURCE_DIR) / "tests" / "data" / name;
}

GoldenTensors::GoldenTensors(const std::filesystem::path& file)
    : bytes_(read_file_bytes(file.string())), st_(parse_safetensors(bytes_, file.string())) {}

const SafetensorsTensor& GoldenTensors::at(const std::string& name) const {
  const SafetensorsTensor* t = st_.find(name);
  if (!t) throw std::runtime_error("golden file has no tensor '" + name + "'");
  return *t;
}

std::vector<int32_t> GoldenTensors::i32(const std::string& name) const {
  const std::vector<int64_t> v = at(name).to_i64();
  return std::vector<int32_t>(v.begin(), v.end());
}

}  // namespace pvn3d::test
