#include "host/io/image_io.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>

// stb is compiled here with static linkage, so another file of the project may compile its own
// copy without clashing symbols.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO
#include <stb/stb_image.h>
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>

namespace pvn3d {

namespace {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot create");
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) throw std::runtime_error(path + ": write failed");
}

void check_size(const std::string& path, int w, int h) {
  if (w <= 0 || h <= 0) throw std::runtime_error(path + ": image has no pixels");
}

// The CRC of PNG chunks (ISO 3309, polynomial 0xEDB88320), table built once.
uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k)
        c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (size_t i = 0; i < n; ++i)
    crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void put_be32(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(static_cast<uint8_t>(v >> 24));
  out.push_back(static_cast<uint8_t>(v >> 16));
  out.push_back(static_cast<uint8_t>(v >> 8));
  out.push_back(static_cast<uint8_t>(v));
}

void put_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t n) {
  put_be32(out, static_cast<uint32_t>(n));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_be32(out, crc32(out.data() + start, n + 4));
}

}  // namespace

Image8 read_image8(const std::string& path, int channels) {
  if (channels != 1 && channels != 3) {
    throw std::invalid_argument("read_image8: channels must be 1 or 3");
  }
  const auto bytes = read_file(path);
  int w = 0, h = 0, c = 0;
  uint8_t* px =
      stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &c, channels);
  if (!px)
    throw std::runtime_error(path + ": not a readable PNG/JPEG (" + stbi_failure_reason() + ")");
  Image8 img;
  img.width = w;
  img.height = h;
  img.channels = channels;
  img.data.assign(px, px + static_cast<size_t>(w) * h * channels);
  stbi_image_free(px);
  check_size(path, w, h);
  return img;
}

Image16 read_png16(const std::string& path) {
  const auto bytes = read_file(path);
  const int n = static_cast<int>(bytes.size());
  int w = 0, h = 0, c = 0;
  if (!stbi_info_from_memory(bytes.data(), n, &w, &h, &c)) {
    throw std::runtime_error(path + ": not a readable PNG (" + stbi_failure_reason() + ")");
  }
  if (!stbi_is_16_bit_from_memory(bytes.data(), n) || c != 1) {
    throw std::runtime_error(path + ": expected a 16-bit single-channel PNG, got " +
                             std::to_string(c) + " channel(s) of " +
                             (stbi_is_16_bit_from_memory(bytes.data(), n) ? "16" : "8") + " bits");
  }
  stbi_us* px = stbi_load_16_from_memory(bytes.data(), n, &w, &h, &c, 1);
  if (!px) throw std::runtime_error(path + ": not a readable PNG (" + stbi_failure_reason() + ")");
  Image16 img;
  img.width = w;
  img.height = h;
  img.data.assign(px, px + static_cast<size_t>(w) * h);
  stbi_image_free(px);
  check_size(path, w, h);
  return img;
}

void write_png8(const std::string& path, const Image8& image) {
  check_size(path, image.width, image.height);
  int len = 0;
  uint8_t* png = stbi_write_png_to_mem(image.data.data(), image.width * image.channels, image.width,
                                       image.height, image.channels, &len);
  if (!png) throw std::runtime_error(path + ": PNG encoding failed");
  try {
    write_file(path, png, static_cast<size_t>(len));
  } catch (...) {
    STBIW_FREE(png);
    throw;
  }
  STBIW_FREE(png);
}

void write_png16(const std::string& path, const Image16& image) {
  check_size(path, image.width, image.height);
  const size_t w = static_cast<size_t>(image.width);
  // Scanlines with filter type 1 (Sub: each byte minus the byte one pixel to the left), samples
  // big-endian as PNG requires. Sub suits depth, which changes slowly along a row.
  const size_t row_bytes = 2 * w;
  std::vector<uint8_t> raw((row_bytes + 1) * image.height);
  std::vector<uint8_t> row(row_bytes);
  for (int y = 0; y < image.height; ++y) {
    for (size_t x = 0; x < w; ++x) {
      const uint16_t v = image.data[y * w + x];
      row[2 * x] = static_cast<uint8_t>(v >> 8);
      row[2 * x + 1] = static_cast<uint8_t>(v & 0xFF);
    }
    uint8_t* dst = &raw[y * (row_bytes + 1)];
    dst[0] = 1;
    for (size_t i = 0; i < row_bytes; ++i)
      dst[1 + i] = static_cast<uint8_t>(row[i] - (i >= 2 ? row[i - 2] : 0));
  }
  int zlen = 0;
  uint8_t* z = stbi_zlib_compress(raw.data(), static_cast<int>(raw.size()), &zlen, 8);
  if (!z) throw std::runtime_error(path + ": zlib compression failed");
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> ihdr;
  put_be32(ihdr, static_cast<uint32_t>(image.width));
  put_be32(ihdr, static_cast<uint32_t>(image.height));
  ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});  // bit depth 16, greyscale, deflate, no interlace
  put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(png, "IDAT", z, static_cast<size_t>(zlen));
  STBIW_FREE(z);
  put_chunk(png, "IEND", nullptr, 0);
  write_file(path, png.data(), png.size());
}

}  // namespace pvn3d
