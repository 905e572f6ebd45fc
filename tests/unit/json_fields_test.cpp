// Regression tests for the JSON file reader, from what the fuzzers found.
#include "host/io/json_fields.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

namespace pvn3d {
namespace {

std::string error_reading(const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("pvn3d_json_test_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << text;
  try {
    read_json_file(path.string());
  } catch (const std::runtime_error& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return "(accepted)";
}

// fuzz_bop_scene: a number too large for a double made nlohmann throw out_of_range, which escaped
// the reader (it caught parse errors only) and terminated the process.
TEST(JsonFields, NumbersTooLargeForADoubleAreRefusedNotThrownThrough) {
  const std::string m = error_reading(R"({"0": {"cam_K": [0.7742E3242264799]}})");
  EXPECT_NE(m.find("not valid JSON"), std::string::npos) << m;
  EXPECT_NE(m.find("number overflow"), std::string::npos) << m;
}

TEST(JsonFields, SyntaxErrorsAndMissingFilesNameTheFile) {
  EXPECT_NE(error_reading("{\"a\": ").find("pvn3d_json_test_"), std::string::npos);
  try {
    read_json_file("/nonexistent/scene_gt.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene_gt.json: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace pvn3d
