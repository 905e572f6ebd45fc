// Names of enumerators for messages, options and JSON, defined once per enum as a table:
//
//   inline constexpr EnumName<GemmVariant> kGemmVariantNames[] = {
//       {GemmVariant::kAuto, "auto"}, {GemmVariant::kTexel, "texel"}, ...};
//   enum_name(kGemmVariantNames, v)                       -> "texel"
//   parse_enum(kGemmVariantNames, "tiled", "GEMM variant") -> GemmVariant::kTiled
//
// so that an enum's printing and parsing cannot disagree and every "unknown ..." message lists
// the valid names the same way.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pvn3d {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

template <typename E, size_t N>
const char* enum_name(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& e : table)
    if (e.value == value) return e.name;
  return "?";
}

// "a, b or c": the valid names, for messages.
template <typename E, size_t N>
std::string enum_choices(const EnumName<E> (&table)[N]) {
  std::string out;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += table[i].name;
  }
  return out;
}

// Throws std::invalid_argument "unknown <what> '<name>' (use a, b or c)".
template <typename E, size_t N>
E parse_enum(const EnumName<E> (&table)[N], std::string_view name, const std::string& what) {
  for (const EnumName<E>& e : table)
    if (name == e.name) return e.value;
  throw std::invalid_argument("unknown " + what + " '" + std::string(name) + "' (use " +
                              enum_choices(table) + ")");
}

}  // namespace pvn3d
