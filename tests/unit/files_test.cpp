// Input files are read only from regular files (a FIFO would block, a device never end, a
// directory is no file) and outputs are checked before the work and written atomically
// (host/io/files.h).
#include "host/io/files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "host/io/image_io.h"
#include "host/io/json_fields.h"
#include "host/model_file.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

namespace fs = std::filesystem;

using test::error_of;

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Files, EveryReaderRefusesAFifoWithoutBlocking) {
  test::TempDir dir;
  const std::string fifo = dir.file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer ever opens the FIFO: a reader that opened it blocking would hang here.
  const std::string want = fifo + ": is a FIFO (named pipe), not a regular file";
  for (const auto& [what, read] : std::vector<std::pair<std::string, std::function<void()>>>{
           {"bytes", [&] { read_regular_file(fifo); }},
           {"image", [&] { read_image8(fifo, 3); }},
           {"depth", [&] { read_png16(fifo); }},
           {"json", [&] { read_json_file(fifo); }},
           {"model", [&] { load_model(fifo); }}}) {
    EXPECT_NE(error_of(read).find(want), std::string::npos) << what << ": " << error_of(read);
  }
}

TEST(Files, DirectoriesAndDevicesAreRefusedByName) {
  test::TempDir dir;
  EXPECT_NE(error_of([&] {
              load_model(dir.path().string());
            }).find(dir.path().string() + ": is a directory, not a file"),
            std::string::npos);
  // /dev/zero never ends; it used to be read as "only 0 bytes: not a safetensors file".
  EXPECT_NE(error_of([] {
              load_model("/dev/zero");
            }).find("/dev/zero: is a character device, not a regular file"),
            std::string::npos);
  EXPECT_NE(error_of([] { read_image8("/dev/null", 3); }).find("character device"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              read_regular_file("/nonexistent/x");
            }).find("/nonexistent/x: cannot open the file: No such file or directory"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              require_directory(dir.file("none"), "a dataset");
            }).find("cannot open a dataset"),
            std::string::npos);
  std::ofstream(dir.file("f")) << "x";
  EXPECT_NE(error_of([&] {
              require_directory(dir.file("f"), "a dataset");
            }).find("is a regular file, not a dataset"),
            std::string::npos);
}

TEST(Files, ALargerFileThanTheLimitIsRefusedBeforeReading) {
  test::TempDir dir;
  std::ofstream(dir.file("big")) << std::string(100, 'x');
  EXPECT_NE(error_of([&] {
              read_regular_file(dir.file("big"), 99);
            }).find("is 100 bytes, larger than the 99 this reader accepts"),
            std::string::npos);
  EXPECT_EQ(read_regular_file(dir.file("big"), 100).size(), 100u);
}

TEST(Files, OutputsAreCheckedBeforeTheWork) {
  test::TempDir dir;
  EXPECT_EQ(error_of([&] { check_output_file(dir.file("ok.json"), "--out"); }), "(accepted)");
  EXPECT_NE(error_of([&] {
              check_output_file(dir.file("nodir/r.json"), "--out");
            }).find("r.json: its folder " + dir.file("nodir") + " does not exist (--out)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              check_output_file(dir.path().string(), "--out");
            }).find("is a directory (--out names a file to write)"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              check_output_file("/dev/null", "--overlay");
            }).find("is a character device, not a file --overlay can write"),
            std::string::npos);
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(dir.file("ro"));
    ::chmod(dir.file("ro").c_str(), 0500);
    EXPECT_NE(error_of([&] {
                check_output_file(dir.file("ro/x"), "--out");
              }).find("cannot write in the folder"),
              std::string::npos);
  }
  EXPECT_TRUE(same_file_path(dir.file("a/../x.png"), dir.file("x.png")));
  EXPECT_TRUE(same_file_path("x.png", "./x.png"));
  EXPECT_FALSE(same_file_path(dir.file("x.png"), dir.file("y.png")));
}

TEST(Files, WritesAreAtomicAndLeaveNoTemporaryFile) {
  test::TempDir dir;
  const std::string path = dir.file("out.json");
  write_file_atomically(path, std::string("first"));
  write_file_atomically(path, std::string("second"));
  EXPECT_EQ(contents(path), "second");
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path()))
    ++entries;
  EXPECT_EQ(entries, 1u) << "a temporary file was left behind";
  // A target that cannot be replaced (a directory) fails, keeps it, and cleans up.
  fs::create_directory(dir.file("d"));
  EXPECT_NE(error_of([&] {
              write_file_atomically(dir.file("d"), std::string("x"));
            }).find(dir.file("d") + ": cannot replace the file"),
            std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir.file("d")));
  entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path()))
    ++entries;
  EXPECT_EQ(entries, 2u);
  EXPECT_NE(error_of([&] {
              write_file_atomically(dir.file("nodir/x"), std::string("x"));
            }).find("cannot create a file in"),
            std::string::npos);
}

}  // namespace
}  // namespace pvn3d
