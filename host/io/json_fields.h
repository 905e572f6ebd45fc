// Reading untrusted JSON files field by field. Every error names the file and the field, e.g.
// "ds/test/000001/scene_gt.json: image 3, instance 0: 'cam_R_m2c': expected 9 numbers, got 8",
// so a malformed dataset is reported, never crashed on or silently misread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace pvn3d {

// JSON files larger than this are refused before they are read (a BOP scene_gt.json of 1000
// frames is a few MB).
constexpr uint64_t kMaxJsonFileBytes = uint64_t{1} << 30;

// The parsed file; throws FileError "PATH: cannot open the file: ...", "PATH: is a FIFO (named
// pipe), not a regular file" or "PATH: not valid JSON: ...".
nlohmann::json read_json_file(const std::string& path);

// `where` is the context printed before the field ("FILE: image 3, instance 0").
const nlohmann::json& json_field(const nlohmann::json& object, const std::string& key,
                                 const std::string& where);
// A finite number.
double json_number(const nlohmann::json& value, const std::string& where, const std::string& key);
// An integer (a JSON number with no fractional part) in [lo, hi].
long long json_integer(const nlohmann::json& value, const std::string& where,
                       const std::string& key, long long lo, long long hi);
// Exactly `n` finite numbers.
std::vector<double> json_numbers(const nlohmann::json& value, size_t n, const std::string& where,
                                 const std::string& key);
Eigen::Matrix3d json_matrix3(const nlohmann::json& value, const std::string& where,
                             const std::string& key);  // 9 numbers, row-major
Eigen::Vector3d json_vector3(const nlohmann::json& value, const std::string& where,
                             const std::string& key);
// A BOP object key ("12") or image key: a non-negative decimal integer, nothing else.
int json_id_key(const std::string& key, const std::string& where);

// Writes `value` with 2-space indentation, atomically (host/io/files.h); throws FileError naming
// the path when the file cannot be written.
void write_json_file(const std::string& path, const nlohmann::json& value);

}  // namespace pvn3d
