// libFuzzer target: the model file reader on arbitrary bytes. The reader may refuse (ModelError)
// but must never crash, hang, read out of bounds or throw anything else.
#include <cstddef>
#include <cstdint>
#include <span>

#include "host/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    pvn3d::parse_model(std::as_bytes(std::span<const uint8_t>(data, size)), "fuzz input");
  } catch (const pvn3d::ModelError&) {
  }
  return 0;
}
