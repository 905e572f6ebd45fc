// What an image file is, read from its header alone (PNG IHDR, JPEG frame header) before anything
// is decoded, and the structural checks every image passes before stb_image sees it.
//
// Readers (host/io/image_io.h) call these first, so that a size, a channel layout or a damaged
// file is refused by name without decoding: a few bytes can claim a 100000 x 100000 image, a
// 261 KB PNG can inflate to 1.6 GB, and stb_image itself neither verifies PNG chunk CRCs nor
// notices a missing IEND chunk or JPEG end-of-image marker.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pvn3d {

// Images larger than this per side are refused before decoding.
constexpr int kMaxImageSide = 16384;

enum class ImageFormat { kPng, kJpeg };

struct ImageHeader {
  ImageFormat format = ImageFormat::kPng;
  int width = 0, height = 0;
  // 1 grey, 2 grey + alpha, 3 colour, 4 colour + alpha (PNG) or CMYK / YCCK (JPEG).
  int channels = 0;
  int bit_depth = 8;             // bits per sample: PNG 1, 2, 4, 8 or 16; JPEG 8 (or 12)
  bool palette = false;          // PNG colour type 3: `channels` is what the palette expands to (3)
  std::string describe() const;  // "16-bit greyscale PNG", "8-bit RGBA PNG", "RGB JPEG", ...
};

// The header of a PNG or JPEG, with its size checked against kMaxImageSide. Throws FileError
// naming `name`: "not a PNG or JPEG file", "truncated PNG: ...", "image is W x H, larger than ...".
ImageHeader decode_image_header(std::span<const uint8_t> bytes, const std::string& name);
// Reads the whole file (regular files only) and decodes its header.
ImageHeader read_image_header(const std::string& path);

// The checks of the whole file before decoding; throws FileError naming `name`:
// PNG: IHDR first, every chunk inside the file, no empty IDAT (stb_image would memcpy into a
// null buffer), every chunk's CRC, an IEND chunk; JPEG: no Huffman table of more than 256 codes
// (stb_image would write past its tables), no scan using an undefined table (it would read past
// them), an end-of-image marker.
void check_image_structure(std::span<const uint8_t> bytes, const std::string& name);

// The header after every check of check_image_structure, in the order that names the most
// specific problem: a PNG's size first, a JPEG's Huffman tables first (what readers call).
ImageHeader decode_checked_header(std::span<const uint8_t> bytes, const std::string& name);

// Whether the image can serve as the network's colour input (`pvn3d estimate --rgb`). Refuses
// (FileError naming `name` and the reason) a greyscale image and a 16-bit greyscale one (a depth
// image given as colour); returns a note for each conversion worth knowing: an alpha channel
// dropped, 16-bit colour reduced to 8 bits, CMYK converted.
std::vector<std::string> check_colour_input(const ImageHeader& h, const std::string& name);

}  // namespace pvn3d
