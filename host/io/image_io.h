// Image files without OpenCV (the library must not need it, only the CLI links it): PNG, JPEG are
// read with stb_image; 8-bit PNGs are written with stb_image_write. stb_image_write cannot write
// 16-bit PNGs, which BOP depth images are, so write_png16 builds the PNG itself (IHDR bit depth
// 16, greyscale) around stb's zlib compressor; any PNG reader, stb_image included, reads it back.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/io/image_header.h"

namespace pvn3d {

struct Image8 {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> data;  // row-major, channels interleaved
  Image8() = default;
  Image8(int w, int h, int c, uint8_t fill = 0)
      : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {}
  uint8_t* pixel(int x, int y) { return &data[(static_cast<size_t>(y) * width + x) * channels]; }
  const uint8_t* pixel(int x, int y) const {
    return &data[(static_cast<size_t>(y) * width + x) * channels];
  }
};

struct Image16 {
  int width = 0, height = 0;
  std::vector<uint16_t> data;  // row-major, one channel
  Image16() = default;
  Image16(int w, int h, uint16_t fill = 0)
      : width(w), height(h), data(static_cast<size_t>(w) * h, fill) {}
  uint16_t& at(int x, int y) { return data[static_cast<size_t>(y) * width + x]; }
  uint16_t at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
};

// A PNG or JPEG converted to `channels` (1 grey, 3 RGB); throws FileError naming the path when
// the file is missing or not a regular file, not a readable image, damaged (a PNG chunk CRC, a
// missing IEND or end-of-image marker), or larger than kMaxImageSide (checked on the header,
// before decoding: image_header.h). Images are written atomically (host/io/files.h).
Image8 read_image8(const std::string& path, int channels);
// A single-channel 16-bit PNG (a BOP depth image). An 8-bit or multi-channel file is refused:
// promoting it would silently scale the values.
Image16 read_png16(const std::string& path);
// The same from bytes in memory; `name` appears in the errors.
Image8 decode_image8(std::span<const uint8_t> bytes, int channels, const std::string& name);
Image16 decode_png16(std::span<const uint8_t> bytes, const std::string& name);

void write_png8(const std::string& path, const Image8& image);
// A single-channel 8-bit PNG compressed by run-length deflate only (zlib's Z_RLE idea: matches at
// distance 1, fixed Huffman codes): about as small as full deflate for masks, which are long
// runs of 0 and 255, and many times faster than stb's general compressor.
void write_mask_png(const std::string& path, const Image8& mask);
void write_png16(const std::string& path, const Image16& image);

}  // namespace pvn3d
