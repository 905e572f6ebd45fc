#include "host/io/image_io.h"

#include "host/io/crc32.h"
#include "host/io/file_error.h"
#include "host/io/files.h"

#include <algorithm>
#include <array>
#include <cstdio>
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

// stb_image decodes what it finds, not what the header we checked against the model announced.
void check_decoded_size(const ImageHeader& h, int w, int ht, const std::string& path) {
  if (w != h.width || ht != h.height)
    throw FileError(path, "decoded " + std::to_string(w) + " x " + std::to_string(ht) +
                              " pixels, the header says " + std::to_string(h.width) + " x " +
                              std::to_string(h.height));
}

// stb's compressor keeps 2 x quality candidates per hash bucket; 5 is its minimum and its fastest:
// sensor-noisy RGB and depth hardly compress either way (measured: 1-2% larger than at 8).
constexpr int kZlibQuality = 5;
// stbi_write_png_to_mem reads a global of this file's stb copy: set once, before any thread.
[[maybe_unused]] const bool kLevelSet = (stbi_write_png_compression_level = kZlibQuality, true);

// The file's checks before stb_image decodes anything: its structure (chunk CRCs, Huffman tables,
// ...) and its size (image_header.h).
ImageHeader checked_header(std::span<const uint8_t> bytes, const std::string& name) {
  if (bytes.size() > static_cast<size_t>(INT32_MAX))
    throw FileError(name, "file too large for an image");
  return decode_checked_header(bytes, name);
}

void write_file(const std::string& path, const uint8_t* data, size_t size) {
  write_file_atomically(path, std::span<const uint8_t>(data, size));
}

void check_size(const std::string& path, int w, int h) {
  if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide)
    throw FileError(path, "cannot write an image of " + std::to_string(w) + " x " +
                              std::to_string(h) + " pixels (1 to " + std::to_string(kMaxImageSide) +
                              " per side)");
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

// Appends bits LSB-first, as deflate packs them.
class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void put(uint32_t bits, int count) {
    acc_ |= static_cast<uint64_t>(bits) << n_;
    n_ += count;
    while (n_ >= 8) {
      out_.push_back(static_cast<uint8_t>(acc_ & 0xFF));
      acc_ >>= 8;
      n_ -= 8;
    }
  }
  // A Huffman code, which deflate stores most significant bit first.
  void put_code(uint32_t code, int count) {
    uint32_t r = 0;
    for (int i = 0; i < count; ++i)
      r |= ((code >> i) & 1u) << (count - 1 - i);
    put(r, count);
  }
  void flush() {
    if (n_ > 0) put(0, 8 - n_);
  }

 private:
  std::vector<uint8_t>& out_;
  uint64_t acc_ = 0;
  int n_ = 0;
};

// The fixed literal/length code of RFC 1951 section 3.2.6.
void put_fixed_symbol(BitWriter& w, int sym) {
  if (sym < 144) {
    w.put_code(0x30 + sym, 8);
  } else if (sym < 256) {
    w.put_code(0x190 + (sym - 144), 9);
  } else if (sym < 280) {
    w.put_code(sym - 256, 7);
  } else {
    w.put_code(0xC0 + (sym - 280), 8);
  }
}

// zlib stream of one fixed-Huffman deflate block with run-length matches (distance 1).
std::vector<uint8_t> zlib_rle(const std::vector<uint8_t>& data) {
  static const int base[] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                             31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static const int extra[] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                              2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  std::vector<uint8_t> out = {0x78, 0x01};
  BitWriter w(out);
  w.put(1, 1);  // BFINAL
  w.put(1, 2);  // BTYPE 01: fixed Huffman
  size_t i = 0;
  const size_t n = data.size();
  while (i < n) {
    size_t run = 0;
    if (i > 0) {
      while (i + run < n && run < 258 && data[i + run] == data[i - 1])
        ++run;
    }
    if (run < 3) {
      put_fixed_symbol(w, data[i]);
      ++i;
      continue;
    }
    int k = 28;
    while (base[k] > static_cast<int>(run))
      --k;
    put_fixed_symbol(w, 257 + k);
    if (extra[k]) w.put(static_cast<uint32_t>(run - base[k]), extra[k]);
    w.put_code(0, 5);  // distance code 0: distance 1
    i += run;
  }
  put_fixed_symbol(w, 256);
  w.flush();
  uint32_t a = 1, b = 0;  // Adler-32
  for (uint8_t v : data) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(out, (b << 16) | a);
  return out;
}

std::vector<uint8_t> png_file(int width, int height, int bit_depth, const uint8_t* zdata,
                              size_t zlen) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> ihdr;
  put_be32(ihdr, static_cast<uint32_t>(width));
  put_be32(ihdr, static_cast<uint32_t>(height));
  // greyscale, deflate, no interlace
  ihdr.insert(ihdr.end(), {static_cast<uint8_t>(bit_depth), 0, 0, 0, 0});
  put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(png, "IDAT", zdata, zlen);
  put_chunk(png, "IEND", nullptr, 0);
  return png;
}

}  // namespace

Image8 read_image8(const std::string& path, int channels) {
  return decode_image8(read_regular_file(path), channels, path);
}

Image16 read_png16(const std::string& path) {
  return decode_png16(read_regular_file(path), path);
}

Image8 decode_image8(std::span<const uint8_t> bytes, int channels, const std::string& path) {
  if (channels != 1 && channels != 3) {
    throw std::invalid_argument("read_image8: channels must be 1 or 3");
  }
  const ImageHeader h = checked_header(bytes, path);
  int w = 0, ht = 0, c = 0;
  uint8_t* px =
      stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &ht, &c, channels);
  if (!px)
    throw FileError(path, "not a readable PNG/JPEG (" + std::string(stbi_failure_reason()) + ")");
  Image8 img;
  img.width = w;
  img.height = ht;
  img.channels = channels;
  img.data.assign(px, px + static_cast<size_t>(w) * ht * channels);
  stbi_image_free(px);
  check_decoded_size(h, w, ht, path);
  return img;
}

Image16 decode_png16(std::span<const uint8_t> bytes, const std::string& path) {
  const ImageHeader h = checked_header(bytes, path);
  if (h.format != ImageFormat::kPng || h.bit_depth != 16 || h.channels != 1 || h.palette) {
    throw FileError(
        path, "expected a 16-bit single-channel PNG, got " +
                  (h.format == ImageFormat::kJpeg ? std::string("a JPEG")
                                                  : std::to_string(h.channels) + " channel(s) of " +
                                                        std::to_string(h.bit_depth) + " bits"));
  }
  const int n = static_cast<int>(bytes.size());
  int w = 0, ht = 0, c = 0;
  stbi_us* px = stbi_load_16_from_memory(bytes.data(), n, &w, &ht, &c, 1);
  if (!px) throw FileError(path, "not a readable PNG (" + std::string(stbi_failure_reason()) + ")");
  Image16 img;
  img.width = w;
  img.height = ht;
  img.data.assign(px, px + static_cast<size_t>(w) * ht);
  stbi_image_free(px);
  check_decoded_size(h, w, ht, path);
  return img;
}

void write_png8(const std::string& path, const Image8& image) {
  check_size(path, image.width, image.height);
  int len = 0;
  uint8_t* png = stbi_write_png_to_mem(image.data.data(), image.width * image.channels, image.width,
                                       image.height, image.channels, &len);
  if (!png) throw FileError(path, "PNG encoding failed");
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
  uint8_t* z = stbi_zlib_compress(raw.data(), static_cast<int>(raw.size()), &zlen, kZlibQuality);
  if (!z) throw FileError(path, "zlib compression failed");
  const std::vector<uint8_t> png =
      png_file(image.width, image.height, 16, z, static_cast<size_t>(zlen));
  STBIW_FREE(z);
  write_file(path, png.data(), png.size());
}

void write_mask_png(const std::string& path, const Image8& mask) {
  check_size(path, mask.width, mask.height);
  if (mask.channels != 1) throw std::invalid_argument(path + ": a mask has one channel");
  const size_t w = static_cast<size_t>(mask.width);
  std::vector<uint8_t> raw((w + 1) * mask.height);
  for (int y = 0; y < mask.height; ++y) {
    raw[y * (w + 1)] = 0;  // filter None: zero rows continue the previous run
    std::copy_n(&mask.data[y * w], w, &raw[y * (w + 1) + 1]);
  }
  const std::vector<uint8_t> z = zlib_rle(raw);
  const std::vector<uint8_t> png = png_file(mask.width, mask.height, 8, z.data(), z.size());
  write_file(path, png.data(), png.size());
}

}  // namespace pvn3d
