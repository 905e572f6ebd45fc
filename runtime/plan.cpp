#include "runtime/plan.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "runtime/context.h"
#include "runtime/descriptor_arena.h"
#include "runtime/error.h"
#include "runtime/memory_plan.h"
#include "runtime/pipeline.h"

namespace pvn3d {

using namespace vkfn;

namespace {

constexpr size_t kStagingAlignment = 16;

size_t align_up(size_t v, size_t a) {
  return (v + a - 1) / a * a;
}

size_t texel_bytes(VkFormat format) {
  switch (format) {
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

const char* access_name(Access a) {
  switch (a) {
    case Access::kRead:
      return "read";
    case Access::kWrite:
      return "write";
    case Access::kReadWrite:
      return "read-write";
  }
  return "?";
}

}  // namespace

// The executor's side of OpRecorder: validates each dispatch against the shader's interface and
// the device's limits, inserts barriers where the hazard tracker says so, and records it.
class Plan::Recorder : public OpRecorder {
 public:
  Recorder(Plan& plan, HazardTracker& hazards) : plan_(plan), hazards_(hazards) {}

  void begin_node(const NodeRecord& node) { node_ = &node; }

  const DeviceInfo& device() const override { return plan_.ctx_.info(); }

  bool texel_buffer_fits(VkFormat format, uint64_t elements) const override {
    return texel_bytes(format) != 0 &&
           plan_.ctx_.format_supports(format, VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) &&
           elements <= plan_.ctx_.limits().max_texel_buffer_elements;
  }

  const Pipeline& pipeline(const ShaderCode& code, const SpecConstants& spec) override {
    return plan_.ctx_.pipelines().get(code, spec);
  }

  void dispatch(const Pipeline& pipeline, std::span<const Binding> bindings,
                std::span<const std::byte> push, std::array<uint32_t, 3> groups) override {
    const ShaderInterface& iface = pipeline.interface();
    const DeviceLimits& lim = plan_.ctx_.limits();
    const std::string& shader = pipeline.name();
    if (bindings.size() != iface.bindings.size())
      throw GraphError("shader " + shader + " has " + std::to_string(iface.bindings.size()) +
                       " bindings but the op bound " + std::to_string(bindings.size()));
    if (push.size() != iface.push_constant_bytes)
      throw GraphError("shader " + shader + " takes " + std::to_string(iface.push_constant_bytes) +
                       " bytes of push constants but the op gave " + std::to_string(push.size()));
    for (int d = 0; d < 3; ++d) {
      if (groups[d] == 0 || groups[d] > lim.max_compute_workgroup_count[d])
        throw GraphError("shader " + shader + ": " + std::to_string(groups[d]) +
                         " workgroups in dimension " + std::to_string(d) + ", outside 1.." +
                         std::to_string(lim.max_compute_workgroup_count[d]));
    }

    std::vector<MemoryRange> reads, writes;
    std::vector<VkDescriptorBufferInfo> buffer_infos(bindings.size());
    std::vector<VkBufferView> texel_views(bindings.size());
    std::vector<VkWriteDescriptorSet> writes_desc(bindings.size());
    uint32_t n_storage = 0, n_uniform_texel = 0, n_storage_texel = 0;
    for (uint32_t b = 0; b < bindings.size(); ++b) {
      const Binding& bind = bindings[b];
      const std::string what = "binding " + std::to_string(b) + " ('" +
                               plan_.graph_.tensor_record(bind.tensor.id).name + "')";
      if (bind.kind != iface.bindings[b])
        throw GraphError("shader " + shader + " declares binding " + std::to_string(b) + " as a " +
                         descriptor_kind_name(iface.bindings[b]) + " but the op bound a " +
                         descriptor_kind_name(bind.kind));
      check_access(bind, what);
      const Location loc = plan_.locate(bind.tensor.id);
      const Buffer& buf = plan_.buffers_[loc.buffer_id];
      MemoryRange range{loc.buffer_id, loc.offset, loc.offset + loc.bytes};
      if (bind.access != Access::kWrite) reads.push_back(range);
      if (bind.access != Access::kRead) writes.push_back(range);

      VkWriteDescriptorSet& w = writes_desc[b];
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
        buffer_infos[b] = {buf.handle(), loc.offset, loc.bytes};
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &buffer_infos[b];
        ++n_storage;
      } else {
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
        texel_views[b] = plan_.views_.get(buf.handle(), bind.texel_format, loc.offset, loc.bytes);
        w.pTexelBufferView = &texel_views[b];
        if (bind.kind == DescriptorKind::kUniformTexelBuffer) {
          w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
          ++n_uniform_texel;
        } else {
          w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
          ++n_storage_texel;
        }
      }
    }

    VkCommandBuffer cmd = plan_.cmd_->handle();
    if (hazards_.needs_barrier(reads, writes)) {
      compute_barrier(cmd);
      hazards_.barrier();
      ++plan_.barriers_;
    }
    hazards_.add(reads, writes);

    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
    if (!writes_desc.empty()) {
      if (plan_.ctx_.uses_push_descriptors()) {
        plan_.ctx_.push_descriptor_fn()(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0,
                                        static_cast<uint32_t>(writes_desc.size()),
                                        writes_desc.data());
      } else {
        VkDescriptorSet set = plan_.descriptors_->allocate(pipeline.set_layout(), n_storage,
                                                           n_uniform_texel, n_storage_texel);
        for (auto& w : writes_desc)
          w.dstSet = set;
        vkUpdateDescriptorSets(plan_.ctx_.device(), static_cast<uint32_t>(writes_desc.size()),
                               writes_desc.data(), 0, nullptr);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0, 1, &set,
                                0, nullptr);
      }
    }
    if (!push.empty())
      vkCmdPushConstants(cmd, pipeline.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                         static_cast<uint32_t>(push.size()), push.data());
    vkCmdDispatch(cmd, groups[0], groups[1], groups[2]);
    ++plan_.dispatches_;
  }

 private:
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
  const NodeRecord* node_ = nullptr;
};

Plan::Plan(Context& ctx, Graph graph, PlanOptions options)
    : ctx_(ctx), graph_(std::move(graph)), options_(options), views_(ctx) {
  graph_.infer_all();
  if (!ctx_.uses_push_descriptors()) descriptors_ = std::make_unique<DescriptorArena>(ctx_);
  plan_memory_and_buffers();
  upload_constants();
  graph_.release_constant_data();
  record();
}

Plan::~Plan() = default;

void Plan::plan_memory_and_buffers() {
  const size_t n_nodes = graph_.num_nodes();
  const int readback_step = static_cast<int>(n_nodes) + 1;
  const size_t n_tensors = graph_.num_tensors();
  std::vector<int> first(n_tensors, -1), last(n_tensors, -1);
  std::vector<bool> written(n_tensors, false);
  auto use = [&](TensorId root, int step) {
    if (first[root.index] < 0) first[root.index] = step;
    first[root.index] = std::min(first[root.index], step);
    last[root.index] = std::max(last[root.index], step);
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
  for (const auto& [name, t] : graph_.outputs()) {
    TensorId root = graph_.root(t).first;
    if (!written[root.index])
      throw GraphError("output '" + name + "' ('" + graph_.tensor_record(t).name +
                       "') is never written by any node");
    use(root, readback_step);
    outputs_[name] = Io{t, graph_.desc(t)};
  }

  // Activations (everything but constants) share arenas by lifetime; constants get their own
  // buffers, all alive for the whole plan.
  const DeviceLimits& lim = ctx_.limits();
  size_t alignment = std::max<size_t>(
      {16, lim.min_storage_buffer_offset_alignment, lim.min_texel_buffer_offset_alignment});
  size_t max_arena = std::min<size_t>(lim.max_buffer_size, lim.max_memory_allocation_size);
  if (options_.max_arena_bytes) max_arena = std::min(max_arena, options_.max_arena_bytes);

  std::vector<MemoryRequest> act, consts;
  std::vector<uint32_t> act_ids, const_ids;
  for (uint32_t t = 0; t < n_tensors; ++t) {
    const TensorRecord& r = graph_.tensor_record(TensorId{t});
    if (r.kind == TensorKind::kView || first[t] < 0) continue;
    const size_t bytes = graph_.desc(TensorId{t}).bytes();
    if (r.kind == TensorKind::kConstant) {
      consts.push_back({r.name, bytes, 0, readback_step});
      const_ids.push_back(t);
    } else {
      act.push_back({r.name, bytes, first[t], last[t]});
      act_ids.push_back(t);
    }
  }
  MemoryPlan act_plan = plan_memory(act, alignment, max_arena);
  MemoryPlan const_plan = plan_memory(consts, alignment, max_arena);

  // Refuse before allocating anything when the whole plan cannot fit: a clear message now rather
  // than an out-of-memory error half-way through, or later on the first frame.
  size_t staging_needed = 0;
  for (const auto& [name, io] : inputs_)
    staging_needed += align_up(io.desc.bytes(), kStagingAlignment);
  for (const auto& [name, io] : outputs_)
    staging_needed += align_up(io.desc.bytes(), kStagingAlignment);
  const uint64_t needed = act_plan.planned_bytes() + const_plan.planned_bytes() + staging_needed;
  const uint64_t limit = ctx_.device_memory_limit(), in_use = ctx_.device_memory_in_use();
  if (in_use + needed > limit) {
    auto mib = [](uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
    throw Error("the graph needs " + mib(needed) + " of device memory (activations " +
                mib(act_plan.planned_bytes()) + ", constants " + mib(const_plan.planned_bytes()) +
                ", staging " + mib(staging_needed) + ") but device '" + ctx_.info().name +
                "' has " + mib(limit > in_use ? limit - in_use : 0) + " left of " + mib(limit) +
                (in_use ? " (" + mib(in_use) + " already in use)" : std::string()));
  }

  root_buffer_.assign(n_tensors, -1);
  root_offset_.assign(n_tensors, 0);
  for (size_t a = 0; a < act_plan.arena_bytes.size(); ++a)
    buffers_.emplace_back(ctx_, act_plan.arena_bytes[a], kTensorBufferUsage, MemoryUse::kDevice,
                          "activation arena " + std::to_string(a));
  const size_t const_base = buffers_.size();
  for (size_t a = 0; a < const_plan.arena_bytes.size(); ++a)
    buffers_.emplace_back(ctx_, const_plan.arena_bytes[a], kTensorBufferUsage, MemoryUse::kDevice,
                          "constant buffer " + std::to_string(a));
  for (size_t i = 0; i < act_ids.size(); ++i) {
    root_buffer_[act_ids[i]] = static_cast<int>(act_plan.placements[i].arena);
    root_offset_[act_ids[i]] = act_plan.placements[i].offset;
  }
  for (size_t i = 0; i < const_ids.size(); ++i) {
    root_buffer_[const_ids[i]] = static_cast<int>(const_base + const_plan.placements[i].arena);
    root_offset_[const_ids[i]] = const_plan.placements[i].offset;
  }

  size_t upload_bytes = 0, readback_bytes = 0;
  for (auto& [name, io] : inputs_) {
    io.staging_offset = upload_bytes;
    upload_bytes = align_up(upload_bytes + io.desc.bytes(), kStagingAlignment);
  }
  for (auto& [name, io] : outputs_) {
    io.staging_offset = readback_bytes;
    readback_bytes = align_up(readback_bytes + io.desc.bytes(), kStagingAlignment);
  }
  if (upload_bytes)
    upload_ = Buffer(ctx_, upload_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::kUpload,
                     "input staging");
  if (readback_bytes)
    readback_ = Buffer(ctx_, readback_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::kReadback,
                       "output staging");

  memory_.planned_bytes = act_plan.planned_bytes();
  memory_.naive_bytes = act_plan.naive_bytes;
  memory_.constant_bytes = const_plan.planned_bytes();
  memory_.staging_bytes = upload_bytes + readback_bytes;
  memory_.arena_count = act_plan.arena_bytes.size();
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
  cmd.submit_and_wait(options_.timeout_ns);
}

void Plan::record() {
  cmd_ = std::make_unique<CommandBuffer>(ctx_);
  if (options_.profile)
    timestamps_ =
        std::make_unique<TimestampPool>(ctx_, static_cast<uint32_t>(2 * graph_.num_nodes()));
  VkCommandBuffer cmd = cmd_->handle();
  cmd_->begin(false);
  if (timestamps_) timestamps_->reset(cmd);

  // The previous run (and the constant upload) must be finished with everything before this run
  // overwrites inputs and activations.
  constexpr VkAccessFlags kAll = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                 VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  constexpr VkPipelineStageFlags kStages =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  memory_barrier(cmd, kStages, kAll, kStages, kAll);

  if (!inputs_.empty()) {
    for (const auto& [name, io] : inputs_) {
      Location loc = locate(io.tensor);
      VkBufferCopy region{io.staging_offset, loc.offset, loc.bytes};
      vkCmdCopyBuffer(cmd, upload_.handle(), buffers_[loc.buffer_id].handle(), 1, &region);
    }
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  }

  HazardTracker hazards;
  Recorder rec(*this, hazards);
  for (size_t i = 0; i < graph_.num_nodes(); ++i) {
    const NodeRecord& n = graph_.node(i);
    std::vector<BoundTensor> ins, outs;
    for (TensorId t : n.inputs)
      ins.push_back({t, graph_.desc(t)});
    for (TensorId t : n.outputs)
      outs.push_back({t, graph_.desc(t)});
    if (timestamps_) timestamps_->write(cmd, static_cast<uint32_t>(2 * i));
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
    if (timestamps_) timestamps_->write(cmd, static_cast<uint32_t>(2 * i + 1));
  }

  if (!outputs_.empty()) {
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    for (const auto& [name, io] : outputs_) {
      Location loc = locate(io.tensor);
      VkBufferCopy region{loc.offset, io.staging_offset, loc.bytes};
      vkCmdCopyBuffer(cmd, buffers_[loc.buffer_id].handle(), readback_.handle(), 1, &region);
    }
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  cmd_->end();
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

void Plan::write_input(const std::string& name, const void* data, size_t bytes, DType dtype) {
  Io& io = find_io(inputs_, name, "input");
  if (io.desc.dtype != dtype)
    throw Error("input '" + name + "' is " + io.desc.str() + " but was given " + dtype_name(dtype) +
                " values");
  if (bytes != io.desc.bytes())
    throw Error("input '" + name + "' is " + io.desc.str() + " (" +
                std::to_string(io.desc.shape.numel()) + " values) but was given " +
                std::to_string(bytes / dtype_size(dtype)));
  std::memcpy(static_cast<char*>(upload_.mapped()) + io.staging_offset, data, bytes);
  io.set = true;
}

void Plan::set_input(const std::string& name, std::span<const float> values) {
  write_input(name, values.data(), values.size_bytes(), DType::kF32);
}

void Plan::set_input(const std::string& name, std::span<const int32_t> values) {
  write_input(name, values.data(), values.size_bytes(), DType::kI32);
}

void Plan::run() {
  for (const auto& [name, io] : inputs_)
    if (!io.set) throw Error("input '" + name + "' was never set");
  if (upload_.handle()) upload_.flush();
  cmd_->submit_and_wait(options_.timeout_ns);
  if (readback_.handle()) readback_.invalidate();
  ++runs_;
}

void Plan::copy_output(const std::string& name, void* out, size_t bytes, DType dtype) const {
  const Io& io = find_io(outputs_, name, "output");
  if (io.desc.dtype != dtype)
    throw Error("output '" + name + "' is " + io.desc.str() + ", not " + dtype_name(dtype));
  if (bytes != io.desc.bytes())
    throw Error("output '" + name + "' has " + std::to_string(io.desc.shape.numel()) +
                " values but the destination holds " + std::to_string(bytes / dtype_size(dtype)));
  if (runs_ == 0) throw Error("output '" + name + "' read before the first run");
  std::memcpy(out, static_cast<const char*>(readback_.mapped()) + io.staging_offset, bytes);
}

void Plan::read_output(const std::string& name, std::span<float> out) const {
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

std::vector<std::string> Plan::input_names() const {
  std::vector<std::string> names;
  for (const auto& [n, io] : inputs_)
    names.push_back(n);
  return names;
}

std::vector<std::string> Plan::output_names() const {
  std::vector<std::string> names;
  for (const auto& [n, io] : outputs_)
    names.push_back(n);
  return names;
}

const TensorDesc& Plan::input_desc(const std::string& name) const {
  return find_io(inputs_, name, "input").desc;
}

const TensorDesc& Plan::output_desc(const std::string& name) const {
  return find_io(outputs_, name, "output").desc;
}

std::vector<NodeProfile> Plan::profile() const {
  std::vector<NodeProfile> out;
  if (!timestamps_ || runs_ == 0) return out;
  std::vector<double> ns = timestamps_->read_ns();
  for (size_t i = 0; i < graph_.num_nodes(); ++i) {
    const NodeRecord& n = graph_.node(i);
    std::vector<TensorDesc> ins, outs;
    for (TensorId t : n.inputs)
      ins.push_back(graph_.desc(t));
    for (TensorId t : n.outputs)
      outs.push_back(graph_.desc(t));
    out.push_back(
        {n.name, n.op->type(), (ns[2 * i + 1] - ns[2 * i]) / 1e6, n.op->flops(ins, outs)});
  }
  return out;
}

}  // namespace pvn3d
