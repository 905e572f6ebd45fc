#include "runtime/hazard_tracker.h"

namespace pvn3d {

namespace {

bool any_overlap(std::span<const MemoryRange> a, const std::vector<MemoryRange>& b) {
  for (const auto& x : a)
    for (const auto& y : b)
      if (x.overlaps(y)) return true;
  return false;
}

}  // namespace

bool HazardTracker::needs_barrier(std::span<const MemoryRange> reads,
                                  std::span<const MemoryRange> writes) const {
  return any_overlap(reads, pending_writes_) || any_overlap(writes, pending_writes_) ||
         any_overlap(writes, pending_reads_);
}

void HazardTracker::barrier() {
  pending_reads_.clear();
  pending_writes_.clear();
}

void HazardTracker::add(std::span<const MemoryRange> reads, std::span<const MemoryRange> writes) {
  pending_reads_.insert(pending_reads_.end(), reads.begin(), reads.end());
  pending_writes_.insert(pending_writes_.end(), writes.begin(), writes.end());
}

}  // namespace pvn3d
