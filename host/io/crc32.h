// CRC-32 as PNG chunks use it (ISO 3309 / ITU-T V.42, polynomial 0xEDB88320): written by our PNG
// encoders, verified by the PNG readers.
#pragma once

#include <cstddef>
#include <cstdint>

namespace pvn3d {

// The CRC of data[0..n); pass the previous result as `crc` to continue a running one.
uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);

}  // namespace pvn3d
