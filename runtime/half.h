// IEEE 754 binary16 ("half") conversion on the host, for fp16 constants and for reading fp16
// tensors back. C++20 has no float16_t; these are exact bit manipulations: float -> half rounds
// to nearest, ties to even (what the shaders' float16_t(...) does on every device we know, and
// what Vulkan requires of a conversion to a 16-bit float type), with overflow to infinity,
// gradual underflow to subnormals, and NaN kept a NaN.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace pvn3d {

uint16_t float_to_half(float value);
float half_to_float(uint16_t bits);

std::vector<uint16_t> floats_to_halves(std::span<const float> values);
std::vector<float> halves_to_floats(std::span<const uint16_t> bits);

// `value` as it is after a round trip through half precision.
inline float round_to_half(float value) {
  return half_to_float(float_to_half(value));
}

}  // namespace pvn3d
