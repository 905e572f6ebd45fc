// Integer helpers shared by the runtime and the kernels: one definition of each.
#pragma once

#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>

#include "runtime/error.h"

namespace pvn3d {

// ceil(a / b) for non-negative a and positive b.
template <std::integral A, std::integral B>
constexpr std::common_type_t<A, B> ceil_div(A a, B b) {
  using T = std::common_type_t<A, B>;
  return (static_cast<T>(a) + static_cast<T>(b) - 1) / static_cast<T>(b);
}

// The smallest multiple of `multiple` that is >= v.
template <std::integral A, std::integral B>
constexpr std::common_type_t<A, B> align_up(A v, B multiple) {
  return ceil_div(v, multiple) * static_cast<std::common_type_t<A, B>>(multiple);
}

// The workgroup count that covers `items` at `per_group` each, as vkCmdDispatch takes it; throws
// GraphError naming `what` when it does not fit 32 bits (the device's own limit is checked when
// the dispatch is recorded).
inline uint32_t group_count(int64_t items, int64_t per_group, const char* what = "work items") {
  const int64_t groups = ceil_div(items, per_group);
  if (items < 0 || per_group <= 0 || groups > static_cast<int64_t>(UINT32_MAX))
    throw GraphError(std::string(what) + ": " + std::to_string(items) + " at " +
                     std::to_string(per_group) + " per workgroup is not a valid dispatch");
  return static_cast<uint32_t>(groups);
}

}  // namespace pvn3d
