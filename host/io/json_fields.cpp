#include "host/io/json_fields.h"

#include "host/io/file_error.h"
#include "host/io/files.h"

#include <cmath>
#include <stdexcept>

namespace pvn3d {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what) {
  throw FileError(where, "'" + key + "': " + what);
}

std::string type_of(const nlohmann::json& v) {
  return v.type_name();
}

}  // namespace

nlohmann::json read_json_file(const std::string& path) {
  // Regular files only (a FIFO would block, a device never end); JSON files are small.
  const std::vector<char> text = read_regular_file<char>(path, kMaxJsonFileBytes);
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    // Not only parse errors: a number too large for a double is out_of_range (found by
    // fuzz_bop_scene; tests/unit/json_fields_test.cpp).
    throw FileError(path, std::string("not valid JSON: ") + e.what());
  }
}

const nlohmann::json& json_field(const nlohmann::json& object, const std::string& key,
                                 const std::string& where) {
  if (!object.is_object()) {
    throw FileError(where, "expected an object with '" + key + "', got " + type_of(object));
  }
  auto it = object.find(key);
  if (it == object.end()) fail(where, key, "missing field");
  return *it;
}

double json_number(const nlohmann::json& value, const std::string& where, const std::string& key) {
  if (!value.is_number()) fail(where, key, "expected a number, got " + type_of(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) fail(where, key, "not a finite number");
  return v;
}

long long json_integer(const nlohmann::json& value, const std::string& where,
                       const std::string& key, long long lo, long long hi) {
  const double v = json_number(value, where, key);
  if (v != std::floor(v)) fail(where, key, "expected an integer, got " + value.dump());
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    fail(
        where, key,
        value.dump() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<long long>(v);
}

std::vector<double> json_numbers(const nlohmann::json& value, size_t n, const std::string& where,
                                 const std::string& key) {
  if (!value.is_array()) fail(where, key, "expected a list of numbers, got " + type_of(value));
  if (value.size() != n) {
    fail(where, key,
         "expected " + std::to_string(n) + " numbers, got " + std::to_string(value.size()));
  }
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    out[i] = json_number(value[i], where, key + "[" + std::to_string(i) + "]");
  }
  return out;
}

Eigen::Matrix3d json_matrix3(const nlohmann::json& value, const std::string& where,
                             const std::string& key) {
  const auto v = json_numbers(value, 9, where, key);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m(r, c) = v[3 * r + c];
  return m;
}

Eigen::Vector3d json_vector3(const nlohmann::json& value, const std::string& where,
                             const std::string& key) {
  const auto v = json_numbers(value, 3, where, key);
  return {v[0], v[1], v[2]};
}

int json_id_key(const std::string& key, const std::string& where) {
  if (key.empty() || key.size() > 9) {
    throw FileError(where, "key '" + key + "' is not an id (a decimal integer)");
  }
  int v = 0;
  for (char c : key) {
    if (c < '0' || c > '9') {
      throw FileError(where, "key '" + key + "' is not an id (a decimal integer)");
    }
    v = v * 10 + (c - '0');
  }
  return v;
}

void write_json_file(const std::string& path, const nlohmann::json& value) {
  write_file_atomically(path, value.dump(2) + "\n");
}

}  // namespace pvn3d
