#include "runtime/plan.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "runtime/context.h"
#include "runtime/descriptor_arena.h"
#include "runtime/dispatch_checks.h"
#include "runtime/error.h"
#include "runtime/half.h"
#include "runtime/int_math.h"
#include "runtime/memory_plan.h"
#include "runtime/pipeline.h"

namespace pvn3d {

using namespace vkfn;

namespace {

constexpr size_t kStagingAlignment = 16;

size_t texel_bytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R16_SFLOAT:
      return 2;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
      return 8;
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32_SINT:
    case VK_FORMAT_R32_UINT:
      return 4;
    case VK_FORMAT_R32G32_SFLOAT:
      return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT:
    case VK_FORMAT_R32G32B32A32_SINT:
    case VK_FORMAT_R32G32B32A32_UINT:
      return 16;
    default:
      return 0;
  }
}

}  // namespace

// The executor's side of OpRecorder: validates each dispatch against the shader's interface and
// the device's limits, inserts barriers where the hazard tracker says so, and records it.
class Plan::Recorder : public OpRecorder {
 public:
  // Records into `cmd`; `count` adds the dispatches and barriers to the plan's totals (once, for
  // the first slot: every slot records the same).
  Recorder(Plan& plan, HazardTracker& hazards, VkCommandBuffer cmd, bool count)
      : plan_(plan), hazards_(hazards), cmd_(cmd), count_(count) {}

  void begin_node(const NodeRecord& node) { node_ = &node; }

  const DeviceInfo& device() const override { return plan_.ctx_.info(); }

  std::string variant_override(const std::string& family) const override {
    return plan_.ctx_.variant_override(family);
  }

  Context& context() const override { return plan_.ctx_; }
  VariantTuner* tuner() const override { return plan_.ctx_.tuner(); }

  bool texel_buffer_fits(VkFormat format, uint64_t elements) const override {
    return texel_bytes(format) != 0 &&
           plan_.ctx_.format_supports(format, VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) &&
           elements <= plan_.ctx_.limits().max_texel_buffer_elements;
  }

  const Pipeline& pipeline(const ShaderCode& code, const SpecConstants& spec) override {
    return plan_.ctx_.pipelines().get(code, spec);
  }

  void dispatch(const Pipeline& pipeline, std::span<const Binding> bindings,
                std::span<const std::byte> push, std::span<const PushMember> push_fields,
                std::array<uint32_t, 3> groups) override {
    const ShaderInterface& iface = pipeline.interface();
    check_dispatch(pipeline, bindings, push.size(), push_fields, groups);
    Descriptors d(bindings.size());
    for (uint32_t b = 0; b < bindings.size(); ++b)
      describe(b, bindings[b], d);

    VkCommandBuffer cmd = cmd_;
    // A barrier only where this dispatch touches memory an earlier one wrote (or reads what
    // this one overwrites): the tracker knows every range since the last barrier.
    if (hazards_.needs_barrier(d.reads, d.writes)) {
      compute_barrier(cmd);
      hazards_.barrier();
      if (count_) ++plan_.barriers_;
    }
    hazards_.add(d.reads, d.writes);

    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
    bind_descriptors(cmd, pipeline, d);
    // The shader's block size: a C++ struct may carry tail padding beyond it.
    if (iface.push_constant_bytes > 0)
      vkCmdPushConstants(cmd, pipeline.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                         iface.push_constant_bytes, push.data());
    vkCmdDispatch(cmd, groups[0], groups[1], groups[2]);
    if (count_) ++plan_.dispatches_;
  }

 private:
  // One dispatch's descriptor writes (the infos they point at live here too) and the memory
  // ranges it reads and writes.
  struct Descriptors {
    explicit Descriptors(size_t n) : buffer_infos(n), texel_views(n), descriptor_writes(n) {}
    std::vector<VkDescriptorBufferInfo> buffer_infos;
    std::vector<VkBufferView> texel_views;
    std::vector<VkWriteDescriptorSet> descriptor_writes;
    uint32_t storage = 0, uniform_texel = 0, storage_texel = 0;
    std::vector<MemoryRange> reads, writes;  // memory ranges, for the hazard tracker
  };

  void check_dispatch(const Pipeline& pipeline, std::span<const Binding> bindings,
                      size_t push_bytes, std::span<const PushMember> push_fields,
                      const std::array<uint32_t, 3>& groups) const {
    const ShaderInterface& iface = pipeline.interface();
    const DeviceLimits& lim = plan_.ctx_.limits();
    const std::string& shader = pipeline.name();
    if (bindings.size() != iface.bindings.size())
      throw GraphError("shader " + shader + " has " + std::to_string(iface.bindings.size()) +
                       " bindings but the op bound " + std::to_string(bindings.size()));
    check_push_constants(shader, iface, push_bytes, push_fields);
    for (int d = 0; d < 3; ++d) {
      if (groups[d] == 0 || groups[d] > lim.max_compute_workgroup_count[d])
        throw GraphError("shader " + shader + ": " + std::to_string(groups[d]) +
                         " workgroups in dimension " + std::to_string(d) + ", outside 1.." +
                         std::to_string(lim.max_compute_workgroup_count[d]));
    }
    for (uint32_t b = 0; b < bindings.size(); ++b) {
      const std::string& tensor = plan_.graph_.tensor_record(bindings[b].tensor.id).name;
      check_binding(shader, b, iface.bindings[b], bindings[b], tensor);
      check_access(bindings[b], "binding " + std::to_string(b) + " ('" + tensor + "')");
    }
  }

  // Binding `b`'s descriptor: a sub-range of its arena (never VK_WHOLE_SIZE: lavapipe's storage
  // range is 128 MiB), within the device's range and alignment limits.
  void describe(uint32_t b, const Binding& bind, Descriptors& d) const {
    const DeviceLimits& lim = plan_.ctx_.limits();
    const std::string what = "binding " + std::to_string(b) + " ('" +
                             plan_.graph_.tensor_record(bind.tensor.id).name + "')";
    const Location loc = plan_.locate(bind.tensor.id);
    const Buffer& buf = plan_.buffers_[loc.buffer_id];
    const MemoryRange range{loc.buffer_id, loc.offset, loc.offset + loc.bytes};
    if (bind.access != Access::kWrite) d.reads.push_back(range);
    if (bind.access != Access::kRead) d.writes.push_back(range);

    VkWriteDescriptorSet& w = d.descriptor_writes[b];
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstBinding = b;
    w.descriptorCount = 1;
    if (bind.kind == DescriptorKind::kStorageBuffer) {
      if (loc.bytes > lim.max_storage_buffer_range)
        throw GraphError(what + " is " + std::to_string(loc.bytes >> 20) +
                         " MiB, more than one storage binding can cover on this device (" +
                         std::to_string(lim.max_storage_buffer_range >> 20) + " MiB)");
      if (loc.offset % lim.min_storage_buffer_offset_alignment != 0)
        throw GraphError(what + " starts at byte " + std::to_string(loc.offset) +
                         ", not a multiple of the device's storage offset alignment " +
                         std::to_string(lim.min_storage_buffer_offset_alignment));
      d.buffer_infos[b] = {buf.handle(), loc.offset, loc.bytes};
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &d.buffer_infos[b];
      ++d.storage;
      return;
    }
    const size_t tb = texel_bytes(bind.texel_format);
    if (tb == 0) throw GraphError(what + " uses a texel format we do not support");
    const uint64_t elements = loc.bytes / tb;
    if (loc.bytes % tb != 0 || !texel_buffer_fits(bind.texel_format, elements))
      throw GraphError(what + " cannot be read as a texel buffer here (" +
                       std::to_string(elements) + " texels, the device allows " +
                       std::to_string(lim.max_texel_buffer_elements) + ")");
    if (loc.offset % lim.min_texel_buffer_offset_alignment != 0)
      throw GraphError(what + " starts at byte " + std::to_string(loc.offset) +
                       ", not a multiple of the device's texel offset alignment " +
                       std::to_string(lim.min_texel_buffer_offset_alignment));
    d.texel_views[b] = plan_.views_.get(buf.handle(), bind.texel_format, loc.offset, loc.bytes);
    w.pTexelBufferView = &d.texel_views[b];
    if (bind.kind == DescriptorKind::kUniformTexelBuffer) {
      w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      ++d.uniform_texel;
    } else {
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
      ++d.storage_texel;
    }
  }

  // Pushed descriptors where the device has them (no sets to allocate), else one set from the
  // plan's descriptor arena, written once here: the command buffer is recorded once.
  void bind_descriptors(VkCommandBuffer cmd, const Pipeline& pipeline, Descriptors& d) const {
    if (d.descriptor_writes.empty()) return;
    const uint32_t count = static_cast<uint32_t>(d.descriptor_writes.size());
    if (plan_.ctx_.uses_push_descriptors()) {
      plan_.ctx_.push_descriptor_fn()(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0,
                                      count, d.descriptor_writes.data());
      return;
    }
    VkDescriptorSet set = plan_.descriptors_->allocate(pipeline.set_layout(), d.storage,
                                                       d.uniform_texel, d.storage_texel);
    for (auto& w : d.descriptor_writes)
      w.dstSet = set;
    vkUpdateDescriptorSets(plan_.ctx_.device(), count, d.descriptor_writes.data(), 0, nullptr);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0, 1, &set, 0,
                            nullptr);
  }

  // A node may read its inputs and read or write its outputs, nothing else.
  void check_access(const Binding& bind, const std::string& what) const {
    const auto& ins = node_->inputs;
    const auto& outs = node_->outputs;
    const bool is_out = std::find(outs.begin(), outs.end(), bind.tensor.id) != outs.end();
    const bool is_in = std::find(ins.begin(), ins.end(), bind.tensor.id) != ins.end();
    if (is_out) return;
    if (is_in && bind.access == Access::kRead) return;
    throw GraphError(what + " is bound for " + access_name(bind.access) +
                     (is_in ? " but it is an input of the node (inputs are read-only)"
                            : " but it is neither an input nor an output of the node"));
  }

  Plan& plan_;
  HazardTracker& hazards_;
  VkCommandBuffer cmd_;
  bool count_;
  const NodeRecord* node_ = nullptr;
};

Plan::Plan(Context& ctx, Graph graph, PlanOptions options)
    : ctx_(ctx), graph_(std::move(graph)), options_(options), views_(ctx) {
  if (options_.slots < 1 || options_.slots > kMaxSlots)
    throw Error("a plan has 1 to " + std::to_string(kMaxSlots) + " slots, not " +
                std::to_string(options_.slots));
  slots_.resize(static_cast<size_t>(options_.slots));
  graph_.infer_all();
  if (!ctx_.uses_push_descriptors()) descriptors_ = std::make_unique<DescriptorArena>(ctx_);
  const MemoryLayout layout = lay_out_memory(compute_lifetimes());
  check_memory_budget(layout);
  allocate(layout);
  upload_constants();
  graph_.release_constant_data();
  record();
}

// Work still in flight (a frame never waited for, or one that timed out) must finish before its
// command buffers and memory go; a lost device returns at once.
Plan::~Plan() {
  for (const Slot& s : slots_) {
    if (!s.in_flight) continue;
    const VkFence fence = s.cmd->fence();
    vkWaitForFences(ctx_.device(), 1, &fence, VK_TRUE, UINT64_MAX);
  }
}

// When each tensor's memory is in use: step 0 is the upload, step i + 1 node i, the last step the
// read-back. Also refuses reads of tensors nothing has written and registers inputs and outputs.
Plan::Lifetimes Plan::compute_lifetimes() {
  const size_t n_nodes = graph_.num_nodes();
  const size_t n_tensors = graph_.num_tensors();
  Lifetimes life;
  life.readback_step = static_cast<int>(n_nodes) + 1;
  life.first.assign(n_tensors, -1);
  life.last.assign(n_tensors, -1);
  std::vector<bool> written(n_tensors, false);
  auto use = [&](TensorId root, int step) {
    if (life.first[root.index] < 0) life.first[root.index] = step;
    life.first[root.index] = std::min(life.first[root.index], step);
    life.last[root.index] = std::max(life.last[root.index], step);
  };

  for (uint32_t t = 0; t < n_tensors; ++t) {
    const TensorRecord& r = graph_.tensor_record(TensorId{t});
    if (r.kind == TensorKind::kInput) {
      use(TensorId{t}, 0);
      written[t] = true;
      inputs_[r.name] = Io{TensorId{t}, *r.desc};
    }
    if (r.kind == TensorKind::kConstant) written[t] = true;
  }
  for (size_t i = 0; i < n_nodes; ++i) {
    const NodeRecord& n = graph_.node(i);
    const int step = static_cast<int>(i) + 1;
    for (TensorId t : n.inputs) {
      TensorId root = graph_.root(t).first;
      if (!written[root.index])
        throw GraphError("node '" + n.name + "' (" + n.op->type() + ") reads '" +
                         graph_.tensor_record(t).name + "', which nothing has written yet");
      use(root, step);
    }
    for (TensorId t : n.outputs) {
      TensorId root = graph_.root(t).first;
      use(root, step);
      written[root.index] = true;
    }
  }
  for (const std::string& name : options_.streamed_inputs) {
    auto it = inputs_.find(name);
    if (it == inputs_.end())
      throw GraphError("streamed input '" + name + "' is not an input of the graph");
    it->second.streamed = true;
  }
  for (const auto& [name, t] : graph_.outputs()) {
    TensorId root = graph_.root(t).first;
    if (!written[root.index])
      throw GraphError("output '" + name + "' ('" + graph_.tensor_record(t).name +
                       "') is never written by any node");
    use(root, life.readback_step);
    outputs_[name] = Io{t, graph_.desc(t)};
  }
  return life;
}

// Activations (everything but constants) share arenas by lifetime; constants get their own
// buffers, all alive for the whole plan. Views and unused tensors take no memory of their own.
Plan::MemoryLayout Plan::lay_out_memory(const Lifetimes& life) const {
  const DeviceLimits& lim = ctx_.limits();
  const size_t alignment = std::max<size_t>(
      {16, lim.min_storage_buffer_offset_alignment, lim.min_texel_buffer_offset_alignment});
  size_t max_arena = std::min<size_t>(lim.max_buffer_size, lim.max_memory_allocation_size);
  if (options_.max_arena_bytes) max_arena = std::min(max_arena, options_.max_arena_bytes);

  MemoryLayout layout;
  std::vector<MemoryRequest> act, consts;
  for (uint32_t t = 0; t < graph_.num_tensors(); ++t) {
    const TensorRecord& r = graph_.tensor_record(TensorId{t});
    if (r.kind == TensorKind::kView || life.first[t] < 0) continue;
    const size_t bytes = graph_.desc(TensorId{t}).bytes();
    if (r.kind == TensorKind::kConstant) {
      consts.push_back({r.name, bytes, 0, life.readback_step});
      layout.constant_ids.push_back(t);
    } else {
      act.push_back({r.name, bytes, life.first[t], life.last[t]});
      layout.activation_ids.push_back(t);
    }
  }
  layout.activations = plan_memory(act, alignment, max_arena);
  layout.constants = plan_memory(consts, alignment, max_arena);
  for (const auto& [name, io] : inputs_)
    layout.upload_bytes = align_up(layout.upload_bytes + io.desc.bytes(), kStagingAlignment);
  for (const auto& [name, io] : outputs_)
    layout.readback_bytes = align_up(layout.readback_bytes + io.desc.bytes(), kStagingAlignment);
  return layout;
}

// Refuses before allocating anything when the whole plan cannot fit: a clear message now rather
// than an out-of-memory error half-way through, or later on the first frame.
void Plan::check_memory_budget(const MemoryLayout& layout) const {
  const uint64_t staging = (layout.upload_bytes + layout.readback_bytes) * slots_.size();
  const uint64_t needed =
      layout.activations.planned_bytes() + layout.constants.planned_bytes() + staging;
  const uint64_t limit = ctx_.device_memory_limit(), in_use = ctx_.device_memory_in_use();
  if (in_use + needed <= limit) return;
  auto mib = [](uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  throw Error("the graph needs " + mib(needed) + " of device memory (activations " +
              mib(layout.activations.planned_bytes()) + ", constants " +
              mib(layout.constants.planned_bytes()) + ", staging " + mib(staging) +
              ") but device '" + ctx_.info().name + "' has " +
              mib(limit > in_use ? limit - in_use : 0) + " left of " + mib(limit) +
              (in_use ? " (" + mib(in_use) + " already in use)" : std::string()));
}

void Plan::allocate(const MemoryLayout& layout) {
  const size_t n_tensors = graph_.num_tensors();
  root_buffer_.assign(n_tensors, -1);
  root_offset_.assign(n_tensors, 0);
  const MemoryPlan& act = layout.activations;
  const MemoryPlan& consts = layout.constants;
  for (size_t a = 0; a < act.arena_bytes.size(); ++a)
    buffers_.emplace_back(ctx_, act.arena_bytes[a], kTensorBufferUsage, MemoryUse::kDevice,
                          "activation arena " + std::to_string(a));
  const size_t const_base = buffers_.size();
  for (size_t a = 0; a < consts.arena_bytes.size(); ++a)
    buffers_.emplace_back(ctx_, consts.arena_bytes[a], kTensorBufferUsage, MemoryUse::kDevice,
                          "constant buffer " + std::to_string(a));
  for (size_t i = 0; i < layout.activation_ids.size(); ++i) {
    root_buffer_[layout.activation_ids[i]] = static_cast<int>(act.placements[i].arena);
    root_offset_[layout.activation_ids[i]] = act.placements[i].offset;
  }
  for (size_t i = 0; i < layout.constant_ids.size(); ++i) {
    root_buffer_[layout.constant_ids[i]] =
        static_cast<int>(const_base + consts.placements[i].arena);
    root_offset_[layout.constant_ids[i]] = consts.placements[i].offset;
  }

  // Staging: every input and output at its own 16-byte aligned offset, in name order.
  size_t offset = 0;
  for (auto& [name, io] : inputs_) {
    io.staging_offset = offset;
    offset = align_up(offset + io.desc.bytes(), kStagingAlignment);
  }
  offset = 0;
  for (auto& [name, io] : outputs_) {
    io.staging_offset = offset;
    offset = align_up(offset + io.desc.bytes(), kStagingAlignment);
  }
  for (size_t i = 0; i < slots_.size(); ++i) {
    const std::string of = slots_.size() > 1 ? " (slot " + std::to_string(i) + ")" : "";
    if (layout.upload_bytes)
      slots_[i].upload = Buffer(ctx_, layout.upload_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                MemoryUse::kUpload, "input staging" + of);
    if (layout.readback_bytes)
      slots_[i].readback = Buffer(ctx_, layout.readback_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  MemoryUse::kReadback, "output staging" + of);
  }

  memory_.planned_bytes = act.planned_bytes();
  memory_.naive_bytes = act.naive_bytes;
  memory_.constant_bytes = consts.planned_bytes();
  memory_.staging_bytes = (layout.upload_bytes + layout.readback_bytes) * slots_.size();
  memory_.arena_count = act.arena_bytes.size();
}

Plan::Location Plan::locate(TensorId t) const {
  auto [root, offset] = graph_.root(t);
  if (root_buffer_[root.index] < 0)
    throw GraphError("tensor '" + graph_.tensor_record(t).name + "' has no memory (unused)");
  return Location{static_cast<uint32_t>(root_buffer_[root.index]),
                  root_offset_[root.index] + offset, graph_.desc(t).bytes()};
}

void Plan::upload_constants() {
  // One staging buffer per constant buffer, filled on the host and copied in one submission.
  std::vector<Buffer> staging;
  CommandBuffer cmd(ctx_);
  cmd.begin(true);
  std::map<uint32_t, size_t> staging_of;
  for (uint32_t t = 0; t < graph_.num_tensors(); ++t) {
    const TensorRecord& r = graph_.tensor_record(TensorId{t});
    if (r.kind != TensorKind::kConstant || root_buffer_[t] < 0) continue;
    const uint32_t b = static_cast<uint32_t>(root_buffer_[t]);
    if (!staging_of.count(b)) {
      staging_of[b] = staging.size();
      staging.emplace_back(ctx_, buffers_[b].size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                           MemoryUse::kUpload, "constant staging");
    }
    std::memcpy(static_cast<char*>(staging[staging_of[b]].mapped()) + root_offset_[t],
                r.data.data(), r.data.size());
  }
  if (staging.empty()) return;
  for (const auto& [b, s] : staging_of) {
    staging[s].flush();
    VkBufferCopy region{0, 0, buffers_[b].size()};
    vkCmdCopyBuffer(cmd.handle(), staging[s].handle(), buffers_[b].handle(), 1, &region);
  }
  cmd.end();
  // Not a run: PlanOptions::timeout_ns bounds runs (an estimator's frames), which may be far
  // shorter than copying a large model's weights.
  cmd.submit_and_wait(std::max(options_.timeout_ns, kDefaultSubmitTimeoutNs));
}

void Plan::record() {
  for (size_t i = 0; i < slots_.size(); ++i)
    record_slot(slots_[i], i == 0);
}

// One slot's command buffer: its staging copied in, every node, its outputs copied back.
void Plan::record_slot(Slot& slot, bool count) {
  slot.cmd = std::make_unique<CommandBuffer>(ctx_);
  if (std::any_of(inputs_.begin(), inputs_.end(),
                  [](const auto& io) { return io.second.streamed; }))
    slot.streams = std::make_unique<CommandBuffer>(ctx_);
  if (options_.profile)
    slot.timestamps =
        std::make_unique<TimestampPool>(ctx_, static_cast<uint32_t>(2 * graph_.num_nodes()));
  VkCommandBuffer cmd = slot.cmd->handle();
  slot.cmd->begin(false);
  if (slot.timestamps) slot.timestamps->reset(cmd);

  // The previous run (of any slot, the streamed inputs' copies and the constant upload) must be
  // finished with everything before this run overwrites inputs and activations.
  constexpr VkAccessFlags kAll = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                 VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  constexpr VkPipelineStageFlags kStages =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  memory_barrier(cmd, kStages, kAll, kStages, kAll);

  bool copied = false;
  for (const auto& [name, io] : inputs_) {
    if (io.streamed) continue;
    Location loc = locate(io.tensor);
    VkBufferCopy region{io.staging_offset, loc.offset, loc.bytes};
    vkCmdCopyBuffer(cmd, slot.upload.handle(), buffers_[loc.buffer_id].handle(), 1, &region);
    copied = true;
  }
  if (copied)
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);

  HazardTracker hazards;
  Recorder rec(*this, hazards, cmd, count);
  for (size_t i = 0; i < graph_.num_nodes(); ++i) {
    const NodeRecord& n = graph_.node(i);
    std::vector<BoundTensor> ins, outs;
    for (TensorId t : n.inputs)
      ins.push_back({t, graph_.desc(t)});
    for (TensorId t : n.outputs)
      outs.push_back({t, graph_.desc(t)});
    if (slot.timestamps) slot.timestamps->write(cmd, static_cast<uint32_t>(2 * i));
    rec.begin_node(n);
    try {
      n.op->record(rec, ins, outs);
    } catch (const GraphError& e) {
      throw GraphError("node '" + n.name + "' (" + n.op->type() + "): " + e.what());
    } catch (const VulkanError&) {
      throw;
    } catch (const std::exception& e) {
      throw GraphError("node '" + n.name + "' (" + n.op->type() + "): " + e.what());
    }
    if (slot.timestamps) slot.timestamps->write(cmd, static_cast<uint32_t>(2 * i + 1));
  }

  if (!outputs_.empty()) {
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    for (const auto& [name, io] : outputs_) {
      Location loc = locate(io.tensor);
      VkBufferCopy region{loc.offset, io.staging_offset, loc.bytes};
      vkCmdCopyBuffer(cmd, buffers_[loc.buffer_id].handle(), slot.readback.handle(), 1, &region);
    }
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  slot.cmd->end();
}

// The copies of the streamed inputs for one submission. Earlier runs read (and may have written)
// those tensors: they must be done with them first. The slot's command buffer, submitted right
// after in the same batch, starts with a barrier that makes the copies visible to its shaders.
void Plan::record_streams(Slot& slot, std::span<const StreamSource> streams) {
  VkCommandBuffer cmd = slot.streams->handle();
  slot.streams->begin(true);
  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                     VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  for (const StreamSource& src : streams) {
    const Location loc = locate(inputs_.at(src.input).tensor);
    const VkBuffer from = src.buffer ? src.buffer : slot.stream_staging.at(src.input).handle();
    VkBufferCopy region{src.buffer ? src.offset : 0, loc.offset, src.bytes};
    vkCmdCopyBuffer(cmd, from, buffers_[loc.buffer_id].handle(), 1, &region);
  }
  slot.streams->end();
}

template <typename Map>
auto& Plan::find_io(Map& ios, const std::string& name, const char* what) {
  auto it = ios.find(name);
  if (it == ios.end()) {
    std::string known;
    for (const auto& [n, io] : ios)
      known += (known.empty() ? "" : ", ") + n;
    throw Error(std::string("the graph has no ") + what + " '" + name + "' (its " + what +
                "s: " + known + ")");
  }
  return it->second;
}

void Plan::select_slot(int slot) {
  if (slot < 0 || slot >= static_cast<int>(slots_.size()))
    throw Error("slot " + std::to_string(slot) + " does not exist (the plan has " +
                std::to_string(slots_.size()) + ")");
  current_ = slot;
}

Plan::Slot& Plan::slot_for_writing(const char* what) {
  Slot& slot = slots_[static_cast<size_t>(current_)];
  if (slot.in_flight)
    throw Error(std::string(what) + " of slot " + std::to_string(current_) +
                " while its submission is in flight: wait() first");
  return slot;
}

void Plan::write_input(const std::string& name, const void* data, size_t bytes, DType dtype) {
  Io& io = find_io(inputs_, name, "input");
  if (io.streamed) throw Error("input '" + name + "' is streamed: use stream_staging()");
  if (io.desc.dtype != dtype)
    throw Error("input '" + name + "' is " + io.desc.str() + " but was given " + dtype_name(dtype) +
                " values");
  if (bytes != io.desc.bytes())
    throw Error("input '" + name + "' is " + io.desc.str() + " (" +
                std::to_string(io.desc.shape.numel()) + " values) but was given " +
                std::to_string(bytes / dtype_size(dtype)));
  Slot& slot = slot_for_writing("input written");
  std::memcpy(static_cast<char*>(slot.upload.mapped()) + io.staging_offset, data, bytes);
  slot.inputs_set.insert(name);
}

void Plan::set_input(const std::string& name, std::span<const float> values) {
  if (find_io(inputs_, name, "input").desc.dtype == DType::kF16) {
    const std::vector<uint16_t> halves = floats_to_halves(values);
    write_input(name, halves.data(), halves.size() * sizeof(uint16_t), DType::kF16);
    return;
  }
  write_input(name, values.data(), values.size_bytes(), DType::kF32);
}

void Plan::set_input(const std::string& name, std::span<const int32_t> values) {
  write_input(name, values.data(), values.size_bytes(), DType::kI32);
}

std::span<std::byte> Plan::stream_staging(const std::string& name, size_t bytes) {
  const Io& io = find_io(inputs_, name, "input");
  if (!io.streamed) throw Error("input '" + name + "' is not streamed: use set_input()");
  if (bytes == 0 || bytes > io.desc.bytes())
    throw Error("streamed input '" + name + "' holds " + std::to_string(io.desc.bytes()) +
                " bytes, asked for " + std::to_string(bytes));
  Slot& slot = slot_for_writing("streamed input written");
  Buffer& staging = slot.stream_staging[name];
  // Grown to what is asked, never shrunk: frames of one camera keep one size.
  if (!staging.handle() || staging.size() < bytes)
    staging = Buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::kUpload,
                     "streamed input '" + name + "' staging");
  return {static_cast<std::byte*>(staging.mapped()), bytes};
}

void Plan::submit(std::span<const StreamSource> streams, const SubmitSync& sync) {
  Slot& slot = slot_for_writing("submission");
  for (const auto& [name, io] : inputs_)
    if (!io.streamed && !slot.inputs_set.count(name))
      throw Error("input '" + name + "' was never set" +
                  (slots_.size() > 1 ? " in slot " + std::to_string(current_) : std::string()));
  std::set<std::string> given;
  for (const StreamSource& src : streams) {
    const Io& io = find_io(inputs_, src.input, "input");
    if (!io.streamed) throw Error("input '" + src.input + "' is not streamed");
    if (!given.insert(src.input).second)
      throw Error("streamed input '" + src.input + "' has two sources");
    if (src.bytes == 0 || src.bytes > io.desc.bytes())
      throw Error("streamed input '" + src.input + "' holds " + std::to_string(io.desc.bytes()) +
                  " bytes, the submission copies " + std::to_string(src.bytes));
    if (!src.buffer) {
      auto it = slot.stream_staging.find(src.input);
      if (it == slot.stream_staging.end() || it->second.size() < src.bytes)
        throw Error("streamed input '" + src.input + "': " + std::to_string(src.bytes) +
                    " bytes asked from a staging that holds fewer (stream_staging() first)");
      it->second.flush();
    }
  }
  for (const auto& [name, io] : inputs_)
    if (io.streamed && !given.count(name))
      throw Error("streamed input '" + name + "' has no source in this submission");
  if (slot.upload.handle()) slot.upload.flush();

  std::vector<VkCommandBuffer> cmds;
  if (slot.streams) {
    record_streams(slot, streams);
    cmds.push_back(slot.streams->handle());
  }
  cmds.push_back(slot.cmd->handle());

  std::vector<VkSemaphore> waits, signals;
  std::vector<VkPipelineStageFlags> stages;
  std::vector<uint64_t> wait_values, signal_values;
  bool timeline = false;
  for (const SemaphoreOp& w : sync.wait) {
    waits.push_back(w.semaphore);
    stages.push_back(w.stage);
    wait_values.push_back(w.value);
    timeline = timeline || w.value != 0;
  }
  for (const SemaphoreOp& g : sync.signal) {
    signals.push_back(g.semaphore);
    signal_values.push_back(g.value);
    timeline = timeline || g.value != 0;
  }
  VkTimelineSemaphoreSubmitInfo values{};
  values.sType = VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO;
  values.waitSemaphoreValueCount = static_cast<uint32_t>(wait_values.size());
  values.pWaitSemaphoreValues = wait_values.data();
  values.signalSemaphoreValueCount = static_cast<uint32_t>(signal_values.size());
  values.pSignalSemaphoreValues = signal_values.data();
  VkSubmitInfo batch{};
  batch.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  batch.pNext = timeline ? &values : nullptr;
  batch.waitSemaphoreCount = static_cast<uint32_t>(waits.size());
  batch.pWaitSemaphores = waits.data();
  batch.pWaitDstStageMask = stages.data();
  batch.commandBufferCount = static_cast<uint32_t>(cmds.size());
  batch.pCommandBuffers = cmds.data();
  batch.signalSemaphoreCount = static_cast<uint32_t>(signals.size());
  batch.pSignalSemaphores = signals.data();
  ctx_.submit(batch, slot.cmd->fence());
  slot.in_flight = true;
}

void Plan::wait() {
  wait_for(options_.timeout_ns);
}

void Plan::wait_for(uint64_t timeout_ns) {
  Slot& slot = slots_[static_cast<size_t>(current_)];
  if (!slot.in_flight) return;
  ctx_.wait(slot.cmd->fence(), timeout_ns);
  slot.in_flight = false;
  if (slot.readback.handle()) slot.readback.invalidate();
  ++slot.runs;
}

bool Plan::poll() const {
  const Slot& slot = slots_[static_cast<size_t>(current_)];
  return !slot.in_flight || ctx_.signalled(slot.cmd->fence());
}

bool Plan::in_flight() const {
  return slots_[static_cast<size_t>(current_)].in_flight;
}

void Plan::run() {
  submit();
  wait();
}

void Plan::copy_output(const std::string& name, void* out, size_t bytes, DType dtype) const {
  const Io& io = find_io(outputs_, name, "output");
  if (io.desc.dtype != dtype)
    throw Error("output '" + name + "' is " + io.desc.str() + ", not " + dtype_name(dtype));
  if (bytes != io.desc.bytes())
    throw Error("output '" + name + "' has " + std::to_string(io.desc.shape.numel()) +
                " values but the destination holds " + std::to_string(bytes / dtype_size(dtype)));
  const Slot& slot = slots_[static_cast<size_t>(current_)];
  if (slot.in_flight)
    throw Error("output '" + name + "' read while its submission is in flight: wait() first");
  if (slot.runs == 0) throw Error("output '" + name + "' read before the first run");
  std::memcpy(out, static_cast<const char*>(slot.readback.mapped()) + io.staging_offset, bytes);
}

void Plan::read_output(const std::string& name, std::span<float> out) const {
  if (find_io(outputs_, name, "output").desc.dtype == DType::kF16) {
    std::vector<uint16_t> halves(out.size());
    copy_output(name, halves.data(), halves.size() * sizeof(uint16_t), DType::kF16);
    const std::vector<float> values = halves_to_floats(halves);
    std::copy(values.begin(), values.end(), out.begin());
    return;
  }
  copy_output(name, out.data(), out.size_bytes(), DType::kF32);
}

void Plan::read_output(const std::string& name, std::span<int32_t> out) const {
  copy_output(name, out.data(), out.size_bytes(), DType::kI32);
}

std::vector<float> Plan::output(const std::string& name) const {
  std::vector<float> v(output_desc(name).shape.numel());
  read_output(name, v);
  return v;
}

const TensorDesc& Plan::input_desc(const std::string& name) const {
  return find_io(inputs_, name, "input").desc;
}

const TensorDesc& Plan::output_desc(const std::string& name) const {
  return find_io(outputs_, name, "output").desc;
}

std::vector<NodeProfile> Plan::profile() const {
  std::vector<NodeProfile> out;
  const Slot& slot = slots_[static_cast<size_t>(current_)];
  if (!slot.timestamps || slot.runs == 0 || slot.in_flight) return out;
  std::vector<double> ns = slot.timestamps->read_ns();
  for (size_t i = 0; i < graph_.num_nodes(); ++i) {
    const NodeRecord& n = graph_.node(i);
    std::vector<TensorDesc> ins, outs;
    for (TensorId t : n.inputs)
      ins.push_back(graph_.desc(t));
    for (TensorId t : n.outputs)
      outs.push_back(graph_.desc(t));
    out.push_back(
        {n.name, n.op->type(), n.stage, (ns[2 * i + 1] - ns[2 * i]) / 1e6, n.op->flops(ins, outs)});
  }
  return out;
}

}  // namespace pvn3d
