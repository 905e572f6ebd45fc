#include "host/safetensors.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/files.h"

namespace pvn3d {

static_assert(std::endian::native == std::endian::little,
              "safetensors data is little-endian; big-endian hosts need byte swapping");

namespace {

// A header larger than this is not a model of ours: refuse before allocating for it.
constexpr uint64_t kMaxHeaderBytes = 64ull << 20;
constexpr int64_t kMaxElements = int64_t{1} << 40;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw SafetensorsError(file + ": " + what);
}

size_t dtype_size(SafetensorsDType t) {
  return t == SafetensorsDType::kI64 ? 8 : 4;
}

const char* dtype_name(SafetensorsDType t) {
  switch (t) {
    case SafetensorsDType::kF32:
      return "F32";
    case SafetensorsDType::kI32:
      return "I32";
    case SafetensorsDType::kI64:
      return "I64";
  }
  return "?";
}

}  // namespace

int64_t SafetensorsTensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape)
    n *= d;
  return n;
}

std::vector<float> SafetensorsTensor::to_f32() const {
  if (dtype != SafetensorsDType::kF32)
    throw SafetensorsError("tensor '" + name + "' is " + dtype_name(dtype) + ", expected F32");
  std::vector<float> v(static_cast<size_t>(numel()));
  if (!v.empty()) std::memcpy(v.data(), data.data(), data.size());
  return v;
}

std::vector<int64_t> SafetensorsTensor::to_i64() const {
  std::vector<int64_t> v(static_cast<size_t>(numel()));
  if (dtype == SafetensorsDType::kI64) {
    if (!v.empty()) std::memcpy(v.data(), data.data(), data.size());
  } else if (dtype == SafetensorsDType::kI32) {
    for (size_t i = 0; i < v.size(); ++i) {
      int32_t x;
      std::memcpy(&x, data.data() + 4 * i, 4);
      v[i] = x;
    }
  } else {
    throw SafetensorsError("tensor '" + name + "' is F32, expected an integer type");
  }
  return v;
}

const SafetensorsTensor* SafetensorsFile::find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

SafetensorsFile parse_safetensors(std::span<const std::byte> bytes, const std::string& file) {
  if (bytes.size() < 8)
    fail(file, "only " + std::to_string(bytes.size()) + " bytes: not a safetensors file");
  uint64_t header_len = 0;
  std::memcpy(&header_len, bytes.data(), 8);
  if (header_len > kMaxHeaderBytes)
    fail(file, "header length " + std::to_string(header_len) + " is absurd (limit " +
                   std::to_string(kMaxHeaderBytes) + "): not a safetensors file");
  if (header_len > bytes.size() - 8)
    fail(file, "header length " + std::to_string(header_len) + " runs past the end of the file (" +
                   std::to_string(bytes.size()) + " bytes): truncated?");
  const char* header_begin = reinterpret_cast<const char*>(bytes.data() + 8);
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(header_begin, header_begin + header_len);
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) fail(file, "header is not a JSON object");
  const std::span<const std::byte> data = bytes.subspan(8 + header_len);

  SafetensorsFile out;
  for (const auto& [key, value] : header.items()) {
    if (key == "__metadata__") {
      if (!value.is_object()) fail(file, "__metadata__ is not an object");
      for (const auto& [mk, mv] : value.items()) {
        if (!mv.is_string()) fail(file, "metadata '" + mk + "' is not a string");
        out.metadata[mk] = mv.get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor '" + key + "'";
    if (!value.is_object()) fail(file, where + " is not an object");
    if (!value.contains("dtype") || !value["dtype"].is_string())
      fail(file, where + " has no dtype");
    if (!value.contains("shape") || !value["shape"].is_array())
      fail(file, where + " has no shape list");
    if (!value.contains("data_offsets") || !value["data_offsets"].is_array() ||
        value["data_offsets"].size() != 2)
      fail(file, where + " has no [begin, end] data_offsets");
    SafetensorsTensor t;
    t.name = key;
    const std::string dtype = value["dtype"].get<std::string>();
    if (dtype == "F32")
      t.dtype = SafetensorsDType::kF32;
    else if (dtype == "I32")
      t.dtype = SafetensorsDType::kI32;
    else if (dtype == "I64")
      t.dtype = SafetensorsDType::kI64;
    else
      fail(file, where + " has dtype " + dtype + "; only F32, I32 and I64 are supported");
    int64_t n = 1;
    for (const auto& d : value["shape"]) {
      if (!d.is_number_integer() || d.get<int64_t>() < 0)
        fail(file, where + " has a shape entry that is not a non-negative integer");
      const int64_t dim = d.get<int64_t>();
      if (dim > 0 && n > kMaxElements / dim) fail(file, where + " has an absurdly large shape");
      n *= dim;
      t.shape.push_back(dim);
    }
    const auto& off = value["data_offsets"];
    if (!off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      fail(file, where + " has data_offsets that are not non-negative integers");
    const uint64_t begin = off[0].get<uint64_t>(), end = off[1].get<uint64_t>();
    if (begin > end || end > data.size())
      fail(file, where + " has data_offsets [" + std::to_string(begin) + ", " +
                     std::to_string(end) + ") outside the " + std::to_string(data.size()) +
                     " data bytes (a truncated file?)");
    if (end - begin != static_cast<uint64_t>(n) * dtype_size(t.dtype))
      fail(file, where + " holds " + std::to_string(end - begin) + " bytes but its shape needs " +
                     std::to_string(static_cast<uint64_t>(n) * dtype_size(t.dtype)));
    t.data = data.subspan(begin, end - begin);
    out.tensors.push_back(std::move(t));
  }
  std::sort(out.tensors.begin(), out.tensors.end(),
            [&](const auto& a, const auto& b) { return a.data.data() < b.data.data(); });
  for (size_t i = 1; i < out.tensors.size(); ++i) {
    const auto& prev = out.tensors[i - 1];
    if (prev.data.data() + prev.data.size() > out.tensors[i].data.data())
      fail(file, "tensors '" + prev.name + "' and '" + out.tensors[i].name + "' overlap");
  }
  return out;
}

std::vector<std::byte> write_safetensors(const std::map<std::string, std::string>& metadata,
                                         const std::vector<SafetensorsOutput>& tensors) {
  nlohmann::json header = nlohmann::json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  uint64_t offset = 0;
  for (const auto& t : tensors) {
    header[t.name] = {{"dtype", dtype_name(t.dtype)},
                      {"shape", t.shape},
                      {"data_offsets", {offset, offset + t.data.size()}}};
    offset += t.data.size();
  }
  std::string text = header.dump();
  while (text.size() % 8 != 0)
    text += ' ';
  std::vector<std::byte> out(8 + text.size() + offset);
  const uint64_t len = text.size();
  std::memcpy(out.data(), &len, 8);
  std::memcpy(out.data() + 8, text.data(), text.size());
  std::byte* dst = out.data() + 8 + text.size();
  for (const auto& t : tensors) {
    if (!t.data.empty()) std::memcpy(dst, t.data.data(), t.data.size());
    dst += t.data.size();
  }
  return out;
}

std::vector<std::byte> read_file_bytes(const std::string& path) {
  // Regular files only: a directory, FIFO or device is refused by name (host/io/files.h).
  try {
    return read_regular_file<std::byte>(path);
  } catch (const FileError& e) {
    throw SafetensorsError(e.what());
  }
}

}  // namespace pvn3d
