// The C++ side of a shader's push-constant block, described member by member so that every
// dispatch is checked against the shader's own declaration (runtime/spirv_reflect.h): same
// members in the same order, same names (ignoring case: GLSL's `Cin` is C++'s `cin`), offsets
// and types. A struct copied by hand from a shader can then no longer drift from it unnoticed.
//
//   struct Push {
//     int32_t cin, h, w;
//     float radius;
//     std::array<uint32_t, 4> shape;
//     PVN3D_PUSH_FIELDS(Push, cin, h, w, radius, shape)
//   };
//
// A shader without a push-constant block is dispatched with NoPush.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "runtime/spirv_reflect.h"

namespace pvn3d {

namespace push_detail {

template <typename T>
struct Scalar;
template <>
struct Scalar<int32_t> {
  static constexpr ScalarType type = ScalarType::kI32;
};
template <>
struct Scalar<uint32_t> {
  static constexpr ScalarType type = ScalarType::kU32;
};
template <>
struct Scalar<float> {
  static constexpr ScalarType type = ScalarType::kF32;
};

// int32_t, uint32_t and float are GLSL's int, uint and float; std::array<T, n> is T[n];
// Vec4<T> (below) is vec4 / ivec4 / uvec4.
template <typename T>
struct Describe {
  static PushMember member(const char* name, size_t offset) {
    static_assert(
        std::is_same_v<T, int32_t> || std::is_same_v<T, uint32_t> || std::is_same_v<T, float>,
        "push-constant members are int32_t, uint32_t, float or std::array of them");
    return PushMember{name, static_cast<uint32_t>(offset), Scalar<T>::type, 1, 0};
  }
};
template <typename T, size_t N>
struct Describe<std::array<T, N>> {
  static PushMember member(const char* name, size_t offset) {
    PushMember m = Describe<T>::member(name, offset);
    m.array_length = static_cast<uint32_t>(N);
    return m;
  }
};

}  // namespace push_detail

// GLSL vec4 / uvec4 members: a 16-byte aligned array of four, described as a vector.
template <typename T>
struct alignas(16) Vec4 {
  std::array<T, 4> v{};
  T& operator[](size_t i) { return v[i]; }
  const T& operator[](size_t i) const { return v[i]; }
};

namespace push_detail {
template <typename T>
struct Describe<Vec4<T>> {
  static PushMember member(const char* name, size_t offset) {
    PushMember m = Describe<T>::member(name, offset);
    m.components = 4;
    return m;
  }
};
template <typename T, size_t N>
struct Describe<std::array<Vec4<T>, N>> {
  static PushMember member(const char* name, size_t offset) {
    PushMember m = Describe<Vec4<T>>::member(name, offset);
    m.array_length = static_cast<uint32_t>(N);
    return m;
  }
};
}  // namespace push_detail

struct NoPush {
  static std::vector<PushMember> push_fields() { return {}; }
};

}  // namespace pvn3d

// A for-each over up to 48 macro arguments (C++20 __VA_OPT__): each of the 4 x 4 x 3 rescans of
// PVN3D_PUSH_EXPAND lets the helper call itself once more.
#define PVN3D_PUSH_PARENS ()
#define PVN3D_PUSH_EXPAND(...) \
  PVN3D_PUSH_EXPAND3(PVN3D_PUSH_EXPAND3(PVN3D_PUSH_EXPAND3(PVN3D_PUSH_EXPAND3(__VA_ARGS__))))
#define PVN3D_PUSH_EXPAND3(...) \
  PVN3D_PUSH_EXPAND2(PVN3D_PUSH_EXPAND2(PVN3D_PUSH_EXPAND2(PVN3D_PUSH_EXPAND2(__VA_ARGS__))))
#define PVN3D_PUSH_EXPAND2(...) \
  PVN3D_PUSH_EXPAND1(PVN3D_PUSH_EXPAND1(PVN3D_PUSH_EXPAND1(__VA_ARGS__)))
#define PVN3D_PUSH_EXPAND1(...) __VA_ARGS__
#define PVN3D_PUSH_FOR_EACH(S, ...) \
  __VA_OPT__(PVN3D_PUSH_EXPAND(PVN3D_PUSH_FOR_EACH_HELPER(S, __VA_ARGS__)))
#define PVN3D_PUSH_FOR_EACH_HELPER(S, field, ...) \
  PVN3D_PUSH_MEMBER(S, field)                     \
  __VA_OPT__(, PVN3D_PUSH_FOR_EACH_AGAIN PVN3D_PUSH_PARENS(S, __VA_ARGS__))
#define PVN3D_PUSH_FOR_EACH_AGAIN() PVN3D_PUSH_FOR_EACH_HELPER
#define PVN3D_PUSH_MEMBER(S, field) \
  ::pvn3d::push_detail::Describe<decltype(S::field)>::member(#field, offsetof(S, field))

// Declares S::push_fields(): the members of push-constant struct S, in declaration order.
#define PVN3D_PUSH_FIELDS(S, ...)                                          \
  static std::vector<::pvn3d::PushMember> push_fields() {                  \
    static_assert(std::is_standard_layout_v<S>, "push structs are plain"); \
    return {PVN3D_PUSH_FOR_EACH(S, __VA_ARGS__)};                          \
  }
