// Plan: a Graph compiled for one Context. Compiling infers shapes, plans memory, uploads the
// constants, creates (or reuses) the pipelines and records the command buffers; a run only copies
// inputs in, submits and waits. Nothing is allocated, created or recorded per run (but for the
// few copies of streamed inputs, below).
//
// Slots (frames in flight): a plan with PlanOptions::slots = S keeps S sets of staging memory
// (inputs and outputs) and S recorded command buffers over its one set of activation memory.
// set_input(), submit(), wait(), poll(), read_output() and profile() address the selected slot
// (select_slot(); slot 0 unless changed). The device runs the submissions of one plan in order
// (each command buffer starts with a barrier against all earlier work on the queue), so slots do
// not make frames run side by side: they let the host fill slot s + 1 and read slot s back while
// the device works.
//
// Streamed inputs (PlanOptions::streamed_inputs): inputs the recorded command buffers do not
// copy. Each submit() copies as many of their bytes as it is told, from the slot's own staging
// (stream_staging(), grown on demand) or from a buffer of the caller's (a frame an application
// rendered on the device), in a short command buffer recorded per submission.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/command.h"
#include "runtime/graph.h"
#include "runtime/hazard_tracker.h"
#include "runtime/memory_plan.h"

namespace pvn3d {

class Context;
class DescriptorArena;

struct PlanOptions {
  // Write a timestamp before and after every node (see profile()).
  bool profile = false;
  uint64_t timeout_ns = kDefaultSubmitTimeoutNs;
  // Upper bound for one arena; 0 means the device's buffer limit.
  size_t max_arena_bytes = 0;
  // Frames in flight, 1 to kMaxSlots (see "Slots" above).
  int slots = 1;
  // Inputs copied per submission (see "Streamed inputs" above).
  std::vector<std::string> streamed_inputs{};
};

constexpr int kMaxSlots = 8;

// One streamed input's bytes for one submission: `bytes` from `buffer` at `offset` (the caller's,
// created with VK_BUFFER_USAGE_TRANSFER_SRC_BIT and its writes made available to this queue), or
// with buffer = VK_NULL_HANDLE from the slot's stream staging at offset 0. Fewer bytes than the
// input holds leave the rest as it was.
struct StreamSource {
  std::string input;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize bytes = 0;
};

// A semaphore a submission waits for (before `stage`) or signals. `value` is a timeline
// semaphore's value; 0 for a binary semaphore.
struct SemaphoreOp {
  VkSemaphore semaphore = VK_NULL_HANDLE;
  uint64_t value = 0;
  VkPipelineStageFlags stage = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
};

struct SubmitSync {
  std::vector<SemaphoreOp> wait, signal;
};

struct MemoryReport {
  size_t planned_bytes = 0;   // activation arenas, after reuse
  size_t naive_bytes = 0;     // every activation tensor in its own place
  size_t constant_bytes = 0;  // weights and other constants
  size_t staging_bytes = 0;   // host-visible input and output copies, all slots
  size_t arena_count = 0;
};

struct NodeProfile {
  std::string name;
  std::string type;
  std::string stage;  // the node's stage tag (Graph::set_stage)
  double ms = 0;
  double flops = 0;
};

class Plan {
 public:
  // The plan keeps the graph (pass a copy to keep using yours); constant data is dropped from it
  // once uploaded.
  Plan(Context& ctx, Graph graph, PlanOptions options = {});
  ~Plan();
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;

  // The slot the calls below address, 0 to slots - 1.
  void select_slot(int slot);
  int slot() const { return current_; }
  int slots() const { return static_cast<int>(slots_.size()); }

  // Inputs stay set (per slot) until overwritten; every input that is not streamed must be set
  // once before the slot's first submission. Refused while the slot's frame is in flight.
  // Float values for an f16 input are rounded to half here (runtime/half.h).
  void set_input(const std::string& name, std::span<const float> values);
  void set_input(const std::string& name, std::span<const int32_t> values);
  // Host memory for the first `bytes` bytes of streamed input `name` in the selected slot, valid
  // until the next call for the same input and slot; refused while the slot is in flight.
  std::span<std::byte> stream_staging(const std::string& name, size_t bytes);

  // Submits the selected slot: `streams` names a source for every streamed input. Throws when
  // the slot is still in flight.
  void submit(std::span<const StreamSource> streams = {}, const SubmitSync& sync = {});
  // Waits for the selected slot's submission (no-op when none is in flight); throws VulkanError
  // with VK_TIMEOUT after PlanOptions::timeout_ns, the slot then still in flight.
  void wait();
  // wait() bounded by `timeout_ns` instead of PlanOptions::timeout_ns: for a run that is not a
  // frame (an estimator's warm-up, which compiles shaders, may take far longer than its frames).
  void wait_for(uint64_t timeout_ns);
  // True when the selected slot has nothing in flight or its submission has finished.
  bool poll() const;
  bool in_flight() const;
  // submit() + wait(), for plans without streamed inputs.
  void run();

  // An f16 output is widened to float.
  void read_output(const std::string& name, std::span<float> out) const;
  void read_output(const std::string& name, std::span<int32_t> out) const;
  std::vector<float> output(const std::string& name) const;

  const TensorDesc& input_desc(const std::string& name) const;
  const TensorDesc& output_desc(const std::string& name) const;

  const MemoryReport& memory() const { return memory_; }
  size_t dispatch_count() const { return dispatches_; }
  size_t barrier_count() const { return barriers_; }
  // Per-node GPU times of the selected slot's last run; empty unless compiled with profile =
  // true.
  std::vector<NodeProfile> profile() const;

 private:
  class Recorder;
  struct Location {
    uint32_t buffer_id = 0;  // index into buffers_
    size_t offset = 0;
    size_t bytes = 0;
  };
  struct Io {
    TensorId tensor;
    TensorDesc desc;
    size_t staging_offset = 0;
    bool streamed = false;
  };
  // One frame in flight's staging memory and command buffers.
  struct Slot {
    Buffer upload, readback;
    std::unique_ptr<CommandBuffer> cmd;      // recorded once
    std::unique_ptr<CommandBuffer> streams;  // re-recorded per submission (streamed inputs)
    std::unique_ptr<TimestampPool> timestamps;
    std::map<std::string, Buffer> stream_staging;
    std::set<std::string> inputs_set;
    bool in_flight = false;
    size_t runs = 0;
  };

  struct Lifetimes {
    std::vector<int> first, last;  // per tensor id: first and last step using it, -1 if unused
    int readback_step = 0;
  };
  struct MemoryLayout {
    MemoryPlan activations, constants;
    std::vector<uint32_t> activation_ids, constant_ids;  // the tensor of each request
    size_t upload_bytes = 0, readback_bytes = 0;
  };
  Lifetimes compute_lifetimes();
  MemoryLayout lay_out_memory(const Lifetimes& life) const;
  void check_memory_budget(const MemoryLayout& layout) const;
  void allocate(const MemoryLayout& layout);
  void upload_constants();
  void record();
  void record_slot(Slot& slot, bool count);
  void record_streams(Slot& slot, std::span<const StreamSource> streams);
  Slot& slot_for_writing(const char* what);
  Location locate(TensorId t) const;
  // The Io named `name` in `ios` (inputs_ or outputs_); throws listing the known names.
  template <typename Map>
  static auto& find_io(Map& ios, const std::string& name, const char* what);
  void write_input(const std::string& name, const void* data, size_t bytes, DType dtype);
  void copy_output(const std::string& name, void* out, size_t bytes, DType dtype) const;

  Context& ctx_;
  Graph graph_;
  PlanOptions options_;
  // Arenas first, then constant buffers; buffer ids index this vector.
  std::vector<Buffer> buffers_;
  std::vector<int> root_buffer_;     // per tensor id: buffer id of a root, -1 if unplaced
  std::vector<size_t> root_offset_;  // per tensor id: offset of a root in its buffer
  std::map<std::string, Io> inputs_;
  std::map<std::string, Io> outputs_;
  std::vector<Slot> slots_;
  int current_ = 0;
  std::unique_ptr<DescriptorArena> descriptors_;
  BufferViewCache views_;
  MemoryReport memory_;
  size_t dispatches_ = 0;
  size_t barriers_ = 0;
};

}  // namespace pvn3d
