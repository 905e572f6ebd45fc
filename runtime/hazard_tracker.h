// Decides where the executor needs a barrier: a dispatch that reads what an earlier dispatch wrote
// (RAW), or writes what an earlier dispatch read or wrote (WAR, WAW), since the last barrier.
// Independent dispatches run back to back. Pure (no Vulkan), unit-tested on its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pvn3d {

struct MemoryRange {
  uint32_t buffer = 0;  // which arena
  size_t begin = 0;
  size_t end = 0;  // exclusive

  bool overlaps(const MemoryRange& o) const {
    return buffer == o.buffer && begin < o.end && o.begin < end;
  }
};

class HazardTracker {
 public:
  // True if an access with these reads and writes must wait for earlier ones.
  bool needs_barrier(std::span<const MemoryRange> reads, std::span<const MemoryRange> writes) const;
  // A barrier was recorded: everything before it is visible.
  void barrier();
  // Notes the accesses of a recorded dispatch.
  void add(std::span<const MemoryRange> reads, std::span<const MemoryRange> writes);

 private:
  std::vector<MemoryRange> pending_reads_;
  std::vector<MemoryRange> pending_writes_;
};

}  // namespace pvn3d
