// Static memory planning: give every tensor a place in one of a few arenas so that tensors whose
// lifetimes overlap never share bytes. Pure (no Vulkan), so it is unit-tested on its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pvn3d {

struct MemoryRequest {
  std::string name;  // for error messages
  size_t bytes = 0;
  int first_use = 0;  // step of the first write or read (inclusive)
  int last_use = 0;   // step of the last read (inclusive)
};

struct Placement {
  uint32_t arena = 0;
  size_t offset = 0;
};

struct MemoryPlan {
  std::vector<Placement> placements;  // one per request, same order
  std::vector<size_t> arena_bytes;
  size_t planned_bytes() const;  // sum of arena sizes
  size_t naive_bytes = 0;        // sum of all requests, what no reuse would cost
};

// Greedy by size: largest tensors first, each at the lowest aligned offset of the first arena
// where it overlaps no placed tensor that is alive at the same time. A new arena opens when a
// tensor fits in no existing one below `max_arena_bytes`. `alignment` must be a power of two.
// Throws GraphError naming the tensor when one request alone exceeds `max_arena_bytes`.
MemoryPlan plan_memory(std::span<const MemoryRequest> requests, size_t alignment,
                       size_t max_arena_bytes);

}  // namespace pvn3d
