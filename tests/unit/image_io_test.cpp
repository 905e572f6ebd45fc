// 16-bit PNG writing (our own encoder around stb's zlib) read back by stb_image, an independent
// decoder, and the refusals of the readers.
#include "host/io/image_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>

#include "tests/support/error_of.h"
#include "tests/support/golden.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ImageIo, Png16RoundTripsEveryBitPattern) {
  test::TempDir dir;
  Image16 img(257, 3);
  for (int x = 0; x < 257; ++x) {
    img.at(x, 0) = static_cast<uint16_t>(x * 255);                // 0 .. 65535 in steps
    img.at(x, 1) = static_cast<uint16_t>(65535 - x * 7);          // high bytes that differ by row
    img.at(x, 2) = static_cast<uint16_t>((x * 40503u) & 0xFFFF);  // scrambled
  }
  write_png16(dir.file("d.png"), img);
  const Image16 back = read_png16(dir.file("d.png"));
  ASSERT_EQ(back.width, 257);
  ASSERT_EQ(back.height, 3);
  EXPECT_EQ(back.data, img.data);
  // IHDR by hand: width 257 = 00 00 01 01, height 3, bit depth 16, colour type 0 (grey).
  const std::string b = bytes_of(dir.file("d.png"));
  ASSERT_GT(b.size(), 33u);
  EXPECT_EQ(b.substr(12, 4), "IHDR");
  EXPECT_EQ(b.substr(16, 8), std::string("\0\0\1\1\0\0\0\3", 8));
  EXPECT_EQ(static_cast<int>(b[24]), 16);
  EXPECT_EQ(static_cast<int>(b[25]), 0);
}

TEST(ImageIo, Png8RoundTripAndChannelConversion) {
  test::TempDir dir;
  Image8 rgb(4, 2, 3);
  for (size_t i = 0; i < rgb.data.size(); ++i)
    rgb.data[i] = static_cast<uint8_t>(i * 11);
  write_png8(dir.file("c.png"), rgb);
  EXPECT_EQ(read_image8(dir.file("c.png"), 3).data, rgb.data);
  Image8 grey(3, 3, 1, 200);
  write_png8(dir.file("g.png"), grey);
  const Image8 g3 = read_image8(dir.file("g.png"), 3);
  EXPECT_EQ(g3.channels, 3);
  EXPECT_EQ(g3.pixel(2, 2)[1], 200);
}

TEST(ImageIo, DepthReaderRefusesEightBitAndGarbage) {
  test::TempDir dir;
  write_png8(dir.file("g.png"), Image8(3, 3, 1, 7));
  try {
    read_png16(dir.file("g.png"));
    FAIL() << "an 8-bit PNG was read as depth";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("expected a 16-bit single-channel PNG"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir.file("junk.png")) << "not a png";
  EXPECT_THROW(read_png16(dir.file("junk.png")), std::runtime_error);
  EXPECT_THROW(read_image8(dir.file("junk.png"), 3), std::runtime_error);
  EXPECT_THROW(read_image8(dir.file("none.png"), 3), std::runtime_error);
  // A PNG cut in half.
  write_png16(dir.file("d.png"), Image16(64, 64, 1234));
  const std::string b = bytes_of(dir.file("d.png"));
  std::ofstream(dir.file("cut.png"), std::ios::binary) << b.substr(0, b.size() / 2);
  EXPECT_THROW(read_png16(dir.file("cut.png")), std::runtime_error);
}

TEST(ImageIo, MaskPngRoundTripsRunsAndNoise) {
  // Long runs (the run-length encoder's matches, lengths 3..258 and beyond), short runs and
  // single pixels (literals), in one mask; stb_image decodes it independently.
  test::TempDir dir;
  Image8 m(700, 5, 1);
  for (int x = 0; x < 700; ++x) {
    m.pixel(x, 1)[0] = x >= 100 && x < 600 ? 255 : 0;
    m.pixel(x, 2)[0] = static_cast<uint8_t>((x * 37) % 3 == 0 ? 255 : 0);
    m.pixel(x, 3)[0] = static_cast<uint8_t>(x % 256);
    m.pixel(x, 4)[0] = x < 3 || (x > 10 && x < 14) ? 255 : 0;
  }
  write_mask_png(dir.file("m.png"), m);
  EXPECT_EQ(read_image8(dir.file("m.png"), 1).data, m.data);
  // A mostly empty VGA mask stays small.
  Image8 big(640, 480, 1);
  for (int y = 200; y < 260; ++y)
    for (int x = 300; x < 380; ++x)
      big.pixel(x, y)[0] = 255;
  write_mask_png(dir.file("big.png"), big);
  EXPECT_EQ(read_image8(dir.file("big.png"), 1).data, big.data);
  EXPECT_LT(bytes_of(dir.file("big.png")).size(), 4000u);
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

// A PNG signature and an IHDR chunk claiming `w` x `h` pixels, then nothing: the size check must
// refuse it before anything is decoded (no pixel data exists to decode).
std::vector<uint8_t> png_header(uint32_t w, uint32_t h) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n',
                              0,    0,   0,   13,  'I',  'H',  'D',  'R'};
  for (uint32_t v : {w, h})
    for (int s = 24; s >= 0; s -= 8)
      png.push_back(static_cast<uint8_t>(v >> s));
  png.insert(png.end(), {8, 2, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGB, CRC left zero
  return png;
}

TEST(ImageIo, HugeImagesAreRefusedBeforeDecoding) {
  for (auto [w, h] : {std::pair{20000u, 10u}, std::pair{10u, 70000u}}) {
    try {
      decode_image8(png_header(w, h), 3, "bomb.png");
      FAIL() << w << " x " << h << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bomb.png: image is " + std::to_string(w) + " x " +
                                           std::to_string(h) + ", larger than the 16384"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

// The bytes of tests/data/regression/NAME (inputs fuzz_image found).
std::vector<uint8_t> regression_bytes(const std::string& name) {
  const std::string path = test::test_data_dir("regression").string() + "/" + name;
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  return {std::istreambuf_iterator<char>(in), {}};
}

// `decode` must throw a runtime_error whose message contains `message`.
void expect_refused(const std::function<void()>& decode, const std::string& message) {
  try {
    decode();
    FAIL() << "the malformed image was decoded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

// fuzz_image: a JPEG whose Huffman table claims more than 256 codes made stb_image write past its
// table arrays (UBSan: index 257 out of bounds in stbi__build_huffman). It is refused before stb
// sees it. Under scripts/test-sanitizers.sh a regression is also caught as memory corruption.
class JpegHuffmanRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(JpegHuffmanRegression, OversizedHuffmanTableIsRefused) {
  const std::vector<uint8_t> bytes = regression_bytes(GetParam());
  ASSERT_FALSE(bytes.empty());
  expect_refused([&] { decode_image8(bytes, 3, "bad.jpg"); },
                 "bad.jpg: malformed JPEG: a Huffman table with");
  EXPECT_THROW(decode_png16(bytes, "bad.jpg"), std::runtime_error);
}

// jpeg_huffman_overflow.jpg: a complete table with more than 256 codes; jpeg_huffman_truncated.jpg:
// a table cut off by the end of the file whose counts present already exceed 256;
// jpeg_huffman_fill_bytes.jpg: fill bytes before the SOI marker, which stb skips (all three found
// by fuzz_image).
INSTANTIATE_TEST_SUITE_P(Files, JpegHuffmanRegression,
                         ::testing::Values("jpeg_huffman_overflow.jpg",
                                           "jpeg_huffman_truncated.jpg",
                                           "jpeg_huffman_fill_bytes.jpg"));

// fuzz_image: a PNG whose first IDAT chunk is empty made stb_image memcpy into a null buffer
// (UBSan: null pointer passed as argument). It is refused before stb sees it.
TEST(ImageIo, PngWithAnEmptyIdatChunkIsRefused) {
  const std::vector<uint8_t> bytes = regression_bytes("png_empty_idat.png");
  ASSERT_FALSE(bytes.empty());
  const std::string message = "bad.png: malformed PNG: an empty IDAT chunk";
  expect_refused([&] { decode_image8(bytes, 3, "bad.png"); }, message);
  expect_refused([&] { decode_png16(bytes, "bad.png"); }, message);
}

// fuzz_image: a baseline scan selecting an AC Huffman table no DHT defined made stb_image read
// past its zeroed table (UBSan: index 18 out of bounds in stbi__jpeg_huff_decode).
TEST(ImageIo, JpegScanWithAnUndefinedHuffmanTableIsRefused) {
  const std::vector<uint8_t> bytes = regression_bytes("jpeg_undefined_huffman_table.jpg");
  ASSERT_FALSE(bytes.empty());
  expect_refused([&] { decode_image8(bytes, 3, "bad.jpg"); },
                 "bad.jpg: malformed JPEG: a scan uses a Huffman table");
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

using test::error_of;

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A PNG signature and a valid IHDR (its CRC computed here by zlib's rule, bit by bit) of the
// given colour type and bit depth, and nothing after it.
std::vector<uint8_t> png_with_header(uint32_t w, uint32_t h, uint8_t depth, uint8_t type) {
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13};
  std::vector<uint8_t> chunk = {'I', 'H', 'D', 'R'};
  for (uint32_t v : {w, h})
    for (int s = 24; s >= 0; s -= 8)
      chunk.push_back(static_cast<uint8_t>(v >> s));
  chunk.insert(chunk.end(), {depth, type, 0, 0, 0});
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t byte : chunk) {
    crc ^= byte;
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xFFFFFFFFu;
  png.insert(png.end(), chunk.begin(), chunk.end());
  for (int s = 24; s >= 0; s -= 8)
    png.push_back(static_cast<uint8_t>(crc >> s));
  return png;
}

// stb_image ignores PNG chunk CRCs: a flipped bit in the compressed depth decoded to wrong depth
// (and poses) without a word. Every chunk's CRC is verified; the byte at fault is named.
TEST(ImageIo, AFlippedByteInAnyChunkFailsItsCrc) {
  test::TempDir dir;
  Image16 depth(64, 48);
  for (size_t i = 0; i < depth.data.size(); ++i)
    depth.data[i] = static_cast<uint16_t>(700 + i % 97);
  write_png16(dir.file("d.png"), depth);
  std::vector<uint8_t> good = file_bytes(dir.file("d.png"));
  ASSERT_EQ(decode_png16(good, "d.png").data, depth.data);
  // IDAT starts after the signature (8) and IHDR (25): its data at 33 + 8.
  ASSERT_EQ(std::string(good.begin() + 37, good.begin() + 41), "IDAT");
  for (size_t at : {size_t{41}, size_t{41 + 50}, size_t{27}}) {
    std::vector<uint8_t> bad = good;
    bad[at] ^= 0x10;
    const std::string chunk = at < 33 ? "'IHDR' at byte 8" : "'IDAT' at byte 33";
    EXPECT_NE(error_of([&] {
                decode_png16(bad, "d.png");
              }).find("d.png: corrupt PNG: chunk " + chunk + " fails its CRC check"),
              std::string::npos)
        << at << ": " << error_of([&] { decode_png16(bad, "d.png"); });
  }
  // The CLI's own depth file too (stb_image decodes the flipped one happily).
  std::vector<uint8_t> frame =
      file_bytes(test::test_data_dir("frame_tiny").string() + "/depth.png");
  ASSERT_FALSE(frame.empty());
  EXPECT_EQ(error_of([&] { decode_png16(frame, "depth.png"); }), "(accepted)");
  frame[frame.size() / 2] ^= 0x01;
  EXPECT_NE(error_of([&] { decode_png16(frame, "depth.png"); }).find("fails its CRC check"),
            std::string::npos);
}

TEST(ImageIo, TruncatedFilesAreNamedAsTruncated) {
  test::TempDir dir;
  write_png8(dir.file("c.png"), Image8(8, 8, 3, 90));
  std::vector<uint8_t> png = file_bytes(dir.file("c.png"));
  png.resize(png.size() - 12);  // without IEND: used to be "not a readable PNG/JPEG ()"
  EXPECT_NE(error_of([&] {
              decode_image8(png, 3, "c.png");
            }).find("c.png: truncated PNG: no IEND chunk (the file ends after"),
            std::string::npos)
      << error_of([&] { decode_image8(png, 3, "c.png"); });
  png.resize(png.size() - 5);  // inside the last IDAT
  EXPECT_NE(error_of([&] {
              decode_image8(png, 3, "c.png");
            }).find("truncated PNG: chunk 'IDAT' at byte 33 runs past the end of the file"),
            std::string::npos);
  // A JPEG cut in its image data: stb_image decoded it, the missing part grey.
  std::vector<uint8_t> jpeg =
      file_bytes(test::test_data_dir("jpeg").string() + "/sample_scene_rgb.jpg");
  ASSERT_GT(jpeg.size(), 1000u);
  EXPECT_EQ(error_of([&] { decode_image8(jpeg, 3, "s.jpg"); }), "(accepted)");
  jpeg.resize(jpeg.size() / 2);
  EXPECT_NE(error_of([&] {
              decode_image8(jpeg, 3, "s.jpg");
            }).find("s.jpg: truncated JPEG: no end-of-image marker"),
            std::string::npos);
}

// A header claiming 100000 x 100000 got stb_image's "unknown image type" (stb refuses it
// itself, then tries the other formats); it gets the documented size error, from the header.
TEST(ImageIo, AHugeHeaderGetsTheSizeErrorNotUnknownType) {
  const std::vector<uint8_t> bomb = png_with_header(100000, 100000, 8, 2);
  for (const std::string& m : {error_of([&] { decode_image8(bomb, 3, "bomb.png"); }),
                               error_of([&] { decode_png16(bomb, "bomb.png"); }),
                               error_of([&] { decode_image_header(bomb, "bomb.png"); })})
    EXPECT_NE(m.find("bomb.png: image is 100000 x 100000, larger than the 16384 pixels per side"),
              std::string::npos)
        << m;
  const ImageHeader h = decode_image_header(png_with_header(640, 480, 16, 0), "d.png");
  EXPECT_EQ(h.width, 640);
  EXPECT_EQ(h.height, 480);
  EXPECT_EQ(h.channels, 1);
  EXPECT_EQ(h.bit_depth, 16);
  EXPECT_EQ(h.describe(), "16-bit greyscale PNG");
}

// The colour input: greyscale and depth images are refused, with the reason; conversions that
// lose something are noted.
TEST(ImageIo, ColourInputRefusesGreyAndDepthAndNotesConversions) {
  auto header = [](uint8_t depth, uint8_t type) {
    return decode_image_header(png_with_header(64, 48, depth, type), "x.png");
  };
  EXPECT_NE(error_of([&] { check_colour_input(header(16, 0), "d.png"); })
                .find("d.png: 16-bit greyscale PNG (a depth image?): the colour input needs an "
                      "8-bit RGB image"),
            std::string::npos);
  for (uint8_t type : {0, 4})
    EXPECT_NE(error_of([&] {
                check_colour_input(header(8, type), "g.png");
              }).find("the colour input needs an RGB image (3 channels), not grey"),
              std::string::npos);
  EXPECT_TRUE(check_colour_input(header(8, 2), "c.png").empty());
  EXPECT_TRUE(check_colour_input(header(8, 3), "p.png").empty()) << "a palette is colour";
  const auto rgba = check_colour_input(header(8, 6), "a.png");
  ASSERT_EQ(rgba.size(), 1u);
  EXPECT_EQ(rgba[0], "a.png: 8-bit RGBA PNG: the alpha channel is ignored");
  const auto rgb16 = check_colour_input(header(16, 2), "w.png");
  ASSERT_EQ(rgb16.size(), 1u);
  EXPECT_EQ(rgb16[0], "w.png: 16-bit RGB PNG: reduced to 8 bits per channel");
  // Real files: the shipped scene's JPEG is colour; a written grey PNG is refused.
  const std::vector<uint8_t> jpeg =
      file_bytes(test::test_data_dir("jpeg").string() + "/sample_scene_rgb.jpg");
  const ImageHeader jh = decode_image_header(jpeg, "s.jpg");
  EXPECT_EQ(jh.format, ImageFormat::kJpeg);
  EXPECT_EQ(jh.channels, 3);
  EXPECT_EQ(jh.width, 160);
  EXPECT_EQ(jh.height, 120);
  EXPECT_TRUE(check_colour_input(jh, "s.jpg").empty());
}

}  // namespace
}  // namespace pvn3d
