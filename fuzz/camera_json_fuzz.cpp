// libFuzzer target: the camera file reader (`pvn3d estimate --camera`). Refusals are
// std::runtime_error naming the field; anything else escaping, or a crash, is a bug.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "host/io/camera_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;  // not JSON: read_json_file refuses it before this point
  try {
    pvn3d::parse_camera_json(j, "fuzz.json");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
