#include "runtime/memory_plan.h"

#include <algorithm>
#include <numeric>

#include "runtime/error.h"
#include "runtime/int_math.h"

namespace pvn3d {

namespace {

bool lifetimes_overlap(const MemoryRequest& a, const MemoryRequest& b) {
  return a.first_use <= b.last_use && b.first_use <= a.last_use;
}

}  // namespace

size_t MemoryPlan::planned_bytes() const {
  return std::accumulate(arena_bytes.begin(), arena_bytes.end(), size_t{0});
}

MemoryPlan plan_memory(std::span<const MemoryRequest> requests, size_t alignment,
                       size_t max_arena_bytes) {
  if (alignment == 0 || (alignment & (alignment - 1)) != 0)
    throw GraphError("memory alignment " + std::to_string(alignment) + " is not a power of two");
  MemoryPlan plan;
  plan.placements.resize(requests.size());
  for (const auto& r : requests) {
    if (r.bytes > max_arena_bytes)
      throw GraphError("tensor '" + r.name + "' needs " + std::to_string(r.bytes >> 20) +
                       " MiB, more than one device buffer can hold (" +
                       std::to_string(max_arena_bytes >> 20) + " MiB)");
    if (r.first_use > r.last_use) throw GraphError("tensor '" + r.name + "' has an empty lifetime");
    plan.naive_bytes += align_up(r.bytes, alignment);
  }

  std::vector<size_t> order(requests.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (requests[a].bytes != requests[b].bytes) return requests[a].bytes > requests[b].bytes;
    return requests[a].first_use < requests[b].first_use;
  });

  // Placed requests per arena, kept sorted by offset.
  std::vector<std::vector<size_t>> arenas;
  for (size_t idx : order) {
    const MemoryRequest& req = requests[idx];
    const size_t size = align_up(std::max<size_t>(req.bytes, 1), alignment);
    bool placed = false;
    for (uint32_t a = 0; a < arenas.size() && !placed; ++a) {
      size_t offset = 0;
      for (size_t other : arenas[a]) {
        if (!lifetimes_overlap(req, requests[other])) continue;
        const Placement& p = plan.placements[other];
        const size_t other_end = p.offset + align_up(requests[other].bytes, alignment);
        if (offset + size <= p.offset) break;  // the gap before `other` fits
        offset = std::max(offset, other_end);
      }
      if (offset + size > max_arena_bytes) continue;
      plan.placements[idx] = {a, offset};
      auto& list = arenas[a];
      auto pos = std::lower_bound(list.begin(), list.end(), offset, [&](size_t other, size_t off) {
        return plan.placements[other].offset < off;
      });
      list.insert(pos, idx);
      placed = true;
    }
    if (!placed) {
      plan.placements[idx] = {static_cast<uint32_t>(arenas.size()), 0};
      arenas.push_back({idx});
    }
  }

  plan.arena_bytes.assign(arenas.size(), 0);
  for (size_t i = 0; i < requests.size(); ++i) {
    const Placement& p = plan.placements[i];
    plan.arena_bytes[p.arena] =
        std::max(plan.arena_bytes[p.arena], p.offset + align_up(requests[i].bytes, alignment));
  }
  return plan;
}

}  // namespace pvn3d
