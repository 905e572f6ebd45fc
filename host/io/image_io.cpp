#include "host/io/image_io.h"

#include <algorithm>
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

// stb's compressor keeps 2 x quality candidates per hash bucket; 5 is its minimum and its fastest:
// sensor-noisy RGB and depth hardly compress either way (measured: 1-2% larger than at 8).
constexpr int kZlibQuality = 5;
// stbi_write_png_to_mem reads a global of this file's stb copy: set once, before any thread.
[[maybe_unused]] const bool kLevelSet = (stbi_write_png_compression_level = kZlibQuality, true);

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
  if (w > kMaxImageSide || h > kMaxImageSide)
    throw std::runtime_error(path + ": image is " + std::to_string(w) + " x " + std::to_string(h) +
                             ", larger than the " + std::to_string(kMaxImageSide) +
                             " pixels per side pvn3d reads");
}

// stb_image's JPEG reader (Debian's libstb 0.0~git20230129) builds each Huffman table without
// checking that its 16 code counts sum to at most 256, and then writes past the table's arrays
// (found by fuzz_image: tests/unit/image_io_test.cpp). Refuse such a table before stb sees it.
// Walking the markers the way stb does proved fragile (stb skips fill bytes before SOI and reads
// a truncated table's missing bytes as 0; fuzz_image found both), so every FF C4 (DHT) byte pair
// of a file that starts like a JPEG is checked: entropy-coded data never contains one (FF is
// always followed by 00 or a restart marker there), so only an odd byte pair inside some other
// segment's payload could be refused needlessly.
void check_jpeg_huffman_tables(std::span<const uint8_t> b, const std::string& name) {
  size_t start = 0;
  while (start < b.size() && b[start] == 0xFF)
    ++start;
  if (start == 0 || start >= b.size() || b[start] != 0xD8) return;           // not a JPEG
  auto at = [&](size_t k) -> unsigned { return k < b.size() ? b[k] : 0u; };  // stb reads 0 past
  bool defined[2][4] = {};  // [DC = 0 / AC = 1][table id] defined by a DHT so far
  for (size_t i = start; i + 1 < b.size(); ++i) {
    if (b[i] != 0xFF) continue;
    const size_t length = (static_cast<size_t>(at(i + 2)) << 8) | at(i + 3);
    if (b[i + 1] == 0xC4) {
      // Tables one after another inside the segment.
      for (size_t p = i + 4; p < b.size() && p < i + 2 + length;) {
        size_t codes = 0;
        for (size_t k = 1; k <= 16; ++k)
          codes += at(p + k);
        if (codes > 256)
          throw std::runtime_error(name + ": malformed JPEG: a Huffman table with " +
                                   std::to_string(codes) + " codes (at most 256)");
        if ((at(p) >> 4) < 2 && (at(p) & 15) < 4) defined[at(p) >> 4][at(p) & 15] = true;
        p += 17 + codes;
      }
    } else if (b[i + 1] == 0xDA) {
      // A scan decoding with a table no DHT defined reads stb's zeroed table past its end
      // (found by fuzz_image: tests/data/regression/jpeg_undefined_huffman_table.jpg). A scan
      // uses its DC table when it starts at coefficient 0 (and is not a DC refinement), its AC
      // table when it reaches past coefficient 0.
      const size_t n = at(i + 4);
      const size_t after = i + 5 + 2 * n;
      const unsigned ss = at(after), se = at(after + 1), ah = at(after + 2) >> 4;
      for (size_t c = 0; c < n; ++c) {
        const unsigned sel = at(i + 6 + 2 * c), dc = sel >> 4, ac = sel & 15;
        const bool needs_dc = ss == 0 && ah == 0, needs_ac = se > 0;
        if ((needs_dc && (dc > 3 || !defined[0][dc])) || (needs_ac && (ac > 3 || !defined[1][ac])))
          throw std::runtime_error(name +
                                   ": malformed JPEG: a scan uses a Huffman table that "
                                   "no DHT segment defines");
      }
    }
  }
}

// stb_image copies each IDAT chunk into its buffer with memcpy before it has allocated one, so a
// PNG whose first IDAT chunk is empty passes a null pointer to memcpy: undefined behaviour (found
// by fuzz_image under UBSan: tests/data/regression/png_empty_idat.png). No encoder writes an empty
// IDAT; refuse one before stb sees it.
void check_png_chunks(std::span<const uint8_t> b, const std::string& name) {
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() < 8 || !std::equal(kSignature, kSignature + 8, b.begin())) return;
  for (size_t i = 8; i + 8 <= b.size();) {
    const size_t length = (static_cast<size_t>(b[i]) << 24) |
                          (static_cast<size_t>(b[i + 1]) << 16) |
                          (static_cast<size_t>(b[i + 2]) << 8) | b[i + 3];
    const bool idat = b[i + 4] == 'I' && b[i + 5] == 'D' && b[i + 6] == 'A' && b[i + 7] == 'T';
    if (idat && length == 0)
      throw std::runtime_error(name + ": malformed PNG: an empty IDAT chunk");
    if (b[i + 4] == 'I' && b[i + 5] == 'E' && b[i + 6] == 'N' && b[i + 7] == 'D') return;
    i += 12 + length;
  }
}

// The header's size, checked before anything is decoded: a few bytes of PNG can claim a
// 30000 x 30000 image, and decoding it first would allocate gigabytes.
void check_header(std::span<const uint8_t> bytes, const std::string& name) {
  int w = 0, h = 0, c = 0;
  check_jpeg_huffman_tables(bytes, name);
  check_png_chunks(bytes, name);
  if (!stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &c))
    throw std::runtime_error(name + ": not a readable PNG/JPEG (" + stbi_failure_reason() + ")");
  check_size(name, w, h);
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
  return decode_image8(read_file(path), channels, path);
}

Image16 read_png16(const std::string& path) {
  return decode_png16(read_file(path), path);
}

Image8 decode_image8(std::span<const uint8_t> bytes, int channels, const std::string& path) {
  if (channels != 1 && channels != 3) {
    throw std::invalid_argument("read_image8: channels must be 1 or 3");
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX))
    throw std::runtime_error(path + ": file too large for an image");
  check_header(bytes, path);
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

Image16 decode_png16(std::span<const uint8_t> bytes, const std::string& path) {
  if (bytes.size() > static_cast<size_t>(INT32_MAX))
    throw std::runtime_error(path + ": file too large for an image");
  check_header(bytes, path);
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
  uint8_t* z = stbi_zlib_compress(raw.data(), static_cast<int>(raw.size()), &zlen, kZlibQuality);
  if (!z) throw std::runtime_error(path + ": zlib compression failed");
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
