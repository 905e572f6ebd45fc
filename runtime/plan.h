// Plan: a Graph compiled for one Context. Compiling infers shapes, plans memory, uploads the
// constants, creates (or reuses) the pipelines and records one command buffer; run() only copies
// inputs in, submits that command buffer and waits. Nothing is allocated, created or recorded
// per run.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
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
};

struct MemoryReport {
  size_t planned_bytes = 0;   // activation arenas, after reuse
  size_t naive_bytes = 0;     // every activation tensor in its own place
  size_t constant_bytes = 0;  // weights and other constants
  size_t staging_bytes = 0;   // host-visible input and output copies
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

  // Inputs stay set until overwritten; every input must be set once before the first run.
  void set_input(const std::string& name, std::span<const float> values);
  void set_input(const std::string& name, std::span<const int32_t> values);
  void run();
  void read_output(const std::string& name, std::span<float> out) const;
  void read_output(const std::string& name, std::span<int32_t> out) const;
  std::vector<float> output(const std::string& name) const;

  const TensorDesc& output_desc(const std::string& name) const;

  const MemoryReport& memory() const { return memory_; }
  size_t dispatch_count() const { return dispatches_; }
  size_t barrier_count() const { return barriers_; }
  // Per-node GPU times of the last run; empty unless compiled with profile = true.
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
    bool set = false;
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
  Buffer upload_;
  Buffer readback_;
  std::map<std::string, Io> inputs_;
  std::map<std::string, Io> outputs_;
  std::unique_ptr<CommandBuffer> cmd_;
  std::unique_ptr<DescriptorArena> descriptors_;
  std::unique_ptr<TimestampPool> timestamps_;
  BufferViewCache views_;
  MemoryReport memory_;
  size_t dispatches_ = 0;
  size_t barriers_ = 0;
  size_t runs_ = 0;
};

}  // namespace pvn3d
