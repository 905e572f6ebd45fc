// libFuzzer target: image decoding (RGB as 8-bit, depth as 16-bit PNG). Refusals are
// std::runtime_error naming the image; anything else, a crash, or a huge allocation (the size
// check runs before decoding) is a bug.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "host/io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  try {
    pvn3d::decode_image8(bytes, 3, "fuzz.png");
  } catch (const std::runtime_error&) {
  }
  try {
    pvn3d::decode_png16(bytes, "fuzz.png");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
