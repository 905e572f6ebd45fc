// The safetensors container (https://huggingface.co/docs/safetensors): an 8-byte little-endian
// header length, a JSON header, raw little-endian tensor data. Parsing validates the whole
// header against the data before returning anything; every error names the file and the entry.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/error.h"

namespace pvn3d {

class SafetensorsError : public Error {
 public:
  using Error::Error;
};

enum class SafetensorsDType { kF32, kI32, kI64 };

struct SafetensorsTensor {
  std::string name;
  SafetensorsDType dtype = SafetensorsDType::kF32;
  std::vector<int64_t> shape;
  std::span<const std::byte> data;  // points into the parsed bytes

  int64_t numel() const;
  std::vector<float> to_f32() const;    // F32 only; throws otherwise
  std::vector<int64_t> to_i64() const;  // I32 or I64
};

struct SafetensorsFile {
  std::map<std::string, std::string> metadata;
  std::vector<SafetensorsTensor> tensors;  // in data order
  const SafetensorsTensor* find(const std::string& name) const;
};

// `bytes` must outlive the result (tensors point into it). Throws SafetensorsError.
SafetensorsFile parse_safetensors(std::span<const std::byte> bytes, const std::string& file);

struct SafetensorsOutput {
  std::string name;
  SafetensorsDType dtype = SafetensorsDType::kF32;
  std::vector<int64_t> shape;
  std::span<const std::byte> data;
};

std::vector<std::byte> write_safetensors(const std::map<std::string, std::string>& metadata,
                                         const std::vector<SafetensorsOutput>& tensors);

// Reads a whole file; throws SafetensorsError naming it when it cannot be read.
std::vector<std::byte> read_file_bytes(const std::string& path);

}  // namespace pvn3d
