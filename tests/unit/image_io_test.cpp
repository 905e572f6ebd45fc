// 16-bit PNG writing (our own encoder around stb's zlib) read back by stb_image, an independent
// decoder, and the refusals of the readers.
#include "host/io/image_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>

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
