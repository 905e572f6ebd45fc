#include "host/io/image_header.h"

#include <algorithm>
#include <cstdio>

#include "host/io/crc32.h"
#include "host/io/file_error.h"
#include "host/io/files.h"

namespace pvn3d {

namespace {

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};

bool is_png(std::span<const uint8_t> b) {
  return b.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, b.begin());
}

// Where a JPEG's SOI marker (FF D8) starts after the fill bytes stb_image skips; npos otherwise.
size_t jpeg_start(std::span<const uint8_t> b) {
  size_t start = 0;
  while (start < b.size() && b[start] == 0xFF)
    ++start;
  if (start == 0 || start >= b.size() || b[start] != 0xD8) return std::string::npos;
  return start - 1;
}

uint32_t be32(std::span<const uint8_t> b, size_t i) {
  return (uint32_t{b[i]} << 24) | (uint32_t{b[i + 1]} << 16) | (uint32_t{b[i + 2]} << 8) | b[i + 3];
}

// A chunk type for a message: its four letters, or hex when they are not letters.
std::string chunk_name(std::span<const uint8_t> b, size_t i) {
  std::string s;
  for (size_t k = 0; k < 4; ++k) {
    const uint8_t c = b[i + k];
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%08X", be32(b, i));
      return hex;
    }
    s += static_cast<char>(c);
  }
  return "'" + s + "'";
}

void check_size(const std::string& name, int64_t w, int64_t h) {
  if (w <= 0 || h <= 0) throw FileError(name, "image has no pixels");
  if (w > kMaxImageSide || h > kMaxImageSide)
    throw FileError(name, "image is " + std::to_string(w) + " x " + std::to_string(h) +
                              ", larger than the " + std::to_string(kMaxImageSide) +
                              " pixels per side pvn3d reads");
}

ImageHeader png_header(std::span<const uint8_t> b, const std::string& name) {
  if (b.size() < 8 + 8 + 13)
    throw FileError(name, "truncated PNG: the file ends inside its IHDR header (" +
                              std::to_string(b.size()) + " bytes)");
  if (be32(b, 8) != 13 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R')
    throw FileError(name, "malformed PNG: the first chunk is not a 13-byte IHDR");
  ImageHeader h;
  h.format = ImageFormat::kPng;
  const uint32_t w = be32(b, 16), ht = be32(b, 20);
  check_size(name, w, ht);
  h.width = static_cast<int>(w);
  h.height = static_cast<int>(ht);
  h.bit_depth = b[24];
  const int type = b[25];
  auto depth_ok = [&](std::initializer_list<int> allowed) {
    return std::find(allowed.begin(), allowed.end(), h.bit_depth) != allowed.end();
  };
  bool ok = false;
  switch (type) {
    case 0:
      h.channels = 1, ok = depth_ok({1, 2, 4, 8, 16});
      break;
    case 2:
      h.channels = 3, ok = depth_ok({8, 16});
      break;
    case 3:
      h.channels = 3, h.palette = true, ok = depth_ok({1, 2, 4, 8});
      break;
    case 4:
      h.channels = 2, ok = depth_ok({8, 16});
      break;
    case 6:
      h.channels = 4, ok = depth_ok({8, 16});
      break;
    default:
      break;
  }
  if (!ok)
    throw FileError(name, "malformed PNG: colour type " + std::to_string(type) +
                              " with bit depth " + std::to_string(h.bit_depth));
  return h;
}

ImageHeader jpeg_header(std::span<const uint8_t> b, size_t soi, const std::string& name) {
  auto at = [&](size_t k) -> unsigned { return k < b.size() ? b[k] : 0u; };
  size_t p = soi + 2;
  while (p + 1 < b.size()) {
    if (b[p] != 0xFF) {  // stb_image skips bytes between segments until the next marker
      ++p;
      continue;
    }
    while (p < b.size() && b[p] == 0xFF)  // fill bytes
      ++p;
    if (p >= b.size()) break;
    const unsigned m = b[p++];
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // markers without a length
    if (m == 0xD9 || m == 0xDA)
      throw FileError(name, "malformed JPEG: no frame header (SOF) before the image data");
    const size_t length = (static_cast<size_t>(at(p)) << 8) | at(p + 1);
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      if (p + 8 > b.size()) break;
      ImageHeader h;
      h.format = ImageFormat::kJpeg;
      h.bit_depth = static_cast<int>(at(p + 2));
      const int64_t height = (int64_t{at(p + 3)} << 8) | at(p + 4);
      const int64_t width = (int64_t{at(p + 5)} << 8) | at(p + 6);
      h.channels = static_cast<int>(at(p + 7));
      check_size(name, width, height);
      h.width = static_cast<int>(width);
      h.height = static_cast<int>(height);
      return h;
    }
    if (length < 2)
      throw FileError(name, "malformed JPEG: a segment of length " + std::to_string(length));
    p += length;
  }
  throw FileError(name, "truncated JPEG: the file ends before its frame header (SOF)");
}

// stb_image copies each IDAT chunk into its buffer with memcpy before it has allocated one, so a
// PNG whose first IDAT chunk is empty passes a null pointer to memcpy: undefined behaviour (found
// by fuzz_image under UBSan: tests/data/regression/png_empty_idat.png). No encoder writes an empty
// IDAT. stb_image also ignores chunk CRCs (a flipped bit in the compressed depth decodes to
// wrong depth, silently) and a missing IEND (a file cut after its last IDAT).
void check_png_chunks(std::span<const uint8_t> b, const std::string& name) {
  // First the hazards to stb_image (an empty IDAT) over every chunk that fits, then the CRCs: a
  // file can be both, and the first is the more specific news.
  for (size_t i = 8; i + 8 <= b.size();) {
    const uint32_t length = be32(b, i);
    if (chunk_name(b, i + 4) == "'IDAT'" && length == 0)
      throw FileError(name, "malformed PNG: an empty IDAT chunk");
    if (length > 0x7FFFFFFFu || i + 12 + length > b.size()) break;
    i += 12 + length;
  }
  for (size_t i = 8;;) {
    if (i + 8 > b.size())
      throw FileError(name, "truncated PNG: no IEND chunk (the file ends after " +
                                std::to_string(b.size()) + " bytes)");
    const uint32_t length = be32(b, i);
    const std::string type = chunk_name(b, i + 4);
    const bool idat = type == "'IDAT'";
    if (length > 0x7FFFFFFFu)
      throw FileError(name, "malformed PNG: chunk " + type + " at byte " + std::to_string(i) +
                                " claims " + std::to_string(length) + " bytes");
    if (idat && length == 0) throw FileError(name, "malformed PNG: an empty IDAT chunk");
    if (i + 12 + length > b.size())
      throw FileError(name, "truncated PNG: chunk " + type + " at byte " + std::to_string(i) +
                                " runs past the end of the file (" + std::to_string(b.size()) +
                                " bytes)");
    const uint32_t stored = be32(b, i + 8 + length);
    const uint32_t computed = crc32(b.data() + i + 4, length + 4);
    if (stored != computed) {
      char crcs[64];
      std::snprintf(crcs, sizeof crcs, "stored %08X, computed %08X", stored, computed);
      throw FileError(name, "corrupt PNG: chunk " + type + " at byte " + std::to_string(i) +
                                " fails its CRC check (" + crcs + "): the file is damaged");
    }
    if (type == "'IEND'") return;
    i += 12 + length;
  }
}

// stb_image's JPEG reader (Debian's libstb 0.0~git20230129) builds each Huffman table without
// checking that its 16 code counts sum to at most 256, and then writes past the table's arrays
// (found by fuzz_image: tests/unit/image_io_test.cpp). Refuse such a table before stb sees it.
// Walking the markers the way stb does proved fragile (stb skips fill bytes before SOI and reads
// a truncated table's missing bytes as 0; fuzz_image found both), so every FF C4 (DHT) byte pair
// of a file that starts like a JPEG is checked: entropy-coded data never contains one (FF is
// always followed by 00 or a restart marker there), so only an odd byte pair inside some other
// segment's payload could be refused needlessly.
void check_jpeg_huffman_tables(std::span<const uint8_t> b, size_t start, const std::string& name) {
  auto at = [&](size_t k) -> unsigned { return k < b.size() ? b[k] : 0u; };  // stb reads 0 past
  bool defined[2][4] = {};  // [DC = 0 / AC = 1][table id] defined by a DHT so far
  for (size_t i = start + 1; i + 1 < b.size(); ++i) {
    if (b[i] != 0xFF) continue;
    const size_t length = (static_cast<size_t>(at(i + 2)) << 8) | at(i + 3);
    if (b[i + 1] == 0xC4) {
      // Tables one after another inside the segment.
      for (size_t p = i + 4; p < b.size() && p < i + 2 + length;) {
        size_t codes = 0;
        for (size_t k = 1; k <= 16; ++k)
          codes += at(p + k);
        if (codes > 256)
          throw FileError(name, "malformed JPEG: a Huffman table with " + std::to_string(codes) +
                                    " codes (at most 256)");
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
          throw FileError(name,
                          "malformed JPEG: a scan uses a Huffman table that no DHT segment "
                          "defines");
      }
    }
  }
}

// stb_image decodes a JPEG cut off inside its image data without a word, the missing part grey.
void check_jpeg_end(std::span<const uint8_t> b, const std::string& name) {
  for (size_t i = b.size(); i >= 2; --i)
    if (b[i - 2] == 0xFF && b[i - 1] == 0xD9) return;
  throw FileError(name, "truncated JPEG: no end-of-image marker (FF D9): the file is cut off");
}

}  // namespace

std::string ImageHeader::describe() const {
  if (format == ImageFormat::kJpeg) {
    const char* kind = channels == 1 ? "greyscale" : channels == 3 ? "colour" : "CMYK";
    return std::string(kind) + " JPEG";
  }
  static const char* const kinds[] = {"", "greyscale", "greyscale + alpha", "RGB", "RGBA"};
  const std::string kind = palette ? "palette" : kinds[std::clamp(channels, 0, 4)];
  return std::to_string(bit_depth) + "-bit " + kind + " PNG";
}

ImageHeader decode_image_header(std::span<const uint8_t> bytes, const std::string& name) {
  if (is_png(bytes)) return png_header(bytes, name);
  const size_t soi = jpeg_start(bytes);
  if (soi != std::string::npos) return jpeg_header(bytes, soi, name);
  throw FileError(name, "not a PNG or JPEG file (" + std::to_string(bytes.size()) +
                            " bytes; the first are not a PNG signature or a JPEG SOI marker)");
}

ImageHeader read_image_header(const std::string& path) {
  return decode_image_header(read_regular_file(path), path);
}

ImageHeader decode_checked_header(std::span<const uint8_t> bytes, const std::string& name) {
  if (is_png(bytes)) {
    const ImageHeader h = png_header(bytes, name);  // the size before anything else
    check_png_chunks(bytes, name);
    return h;
  }
  check_image_structure(bytes, name);  // JPEG: the Huffman tables before the frame header
  return decode_image_header(bytes, name);
}

void check_image_structure(std::span<const uint8_t> bytes, const std::string& name) {
  if (is_png(bytes)) {
    png_header(bytes, name);
    check_png_chunks(bytes, name);
    return;
  }
  const size_t soi = jpeg_start(bytes);
  if (soi == std::string::npos) {
    decode_image_header(bytes, name);  // throws: not a PNG or JPEG
    return;
  }
  check_jpeg_huffman_tables(bytes, soi, name);
  jpeg_header(bytes, soi, name);
  check_jpeg_end(bytes, name);
}

std::vector<std::string> check_colour_input(const ImageHeader& h, const std::string& name) {
  std::vector<std::string> notes;
  const std::string what = h.describe();
  if (h.channels <= 2) {
    if (h.format == ImageFormat::kPng && h.bit_depth == 16 && !h.palette)
      throw FileError(name, what + " (a depth image?): the colour input needs an 8-bit RGB image");
    throw FileError(name, what + ": the colour input needs an RGB image (3 channels), not grey");
  }
  if (h.format == ImageFormat::kPng && h.bit_depth == 16)
    notes.push_back(name + ": " + what + ": reduced to 8 bits per channel");
  if (h.format == ImageFormat::kPng && h.channels == 4)
    notes.push_back(name + ": " + what + ": the alpha channel is ignored");
  if (h.format == ImageFormat::kJpeg && h.channels == 4)
    notes.push_back(name + ": " + what + ": converted to RGB");
  if (h.format == ImageFormat::kJpeg && h.channels != 1 && h.channels != 3 && h.channels != 4)
    throw FileError(name, "a JPEG with " + std::to_string(h.channels) + " components");
  return notes;
}

}  // namespace pvn3d
