#include "runtime/graph.h"

#include <cstring>

#include "runtime/error.h"
#include "runtime/half.h"

namespace pvn3d {

namespace {

// A zero-sized dimension would give a zero-byte binding, which Vulkan forbids; refuse it where
// the tensor is made, naming it, rather than at recording.
void check_desc(const std::string& name, const TensorDesc& desc) {
  for (int64_t d : desc.shape.dims()) {
    if (d <= 0)
      throw GraphError("tensor '" + name + "' has shape " + desc.shape.str() +
                       ": every dimension must be at least 1");
  }
}

template <typename T>
std::vector<std::byte> copy_bytes(std::span<const T> values) {
  std::vector<std::byte> bytes(values.size_bytes());
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

const char* kind_name(TensorKind k) {
  switch (k) {
    case TensorKind::kInput:
      return "input";
    case TensorKind::kConstant:
      return "constant";
    case TensorKind::kDeclared:
      return "tensor";
    case TensorKind::kNodeOutput:
      return "node output";
    case TensorKind::kView:
      return "view";
  }
  return "?";
}

}  // namespace

// Names are unique across all tensor kinds: inputs, outputs, profiles and messages refer to
// tensors by name, so a duplicate would make one of them ambiguous.
TensorId Graph::add_tensor(TensorRecord record) {
  if (record.name.empty()) throw GraphError("a tensor needs a name");
  if (names_.count(record.name))
    throw GraphError("the name '" + record.name + "' is used twice (a " +
                     kind_name(tensors_[names_[record.name].index].kind) + " and a " +
                     kind_name(record.kind) + ")");
  if (record.desc) check_desc(record.name, *record.desc);
  TensorId id{static_cast<uint32_t>(tensors_.size())};
  names_[record.name] = id;
  inferred_desc_.push_back(record.desc);
  tensors_.push_back(std::move(record));
  return id;
}

void Graph::check_id(TensorId t, const std::string& what) const {
  if (!t.valid() || t.index >= tensors_.size())
    throw GraphError(what + ": the tensor id does not belong to this graph");
}

TensorId Graph::input(const std::string& name, TensorDesc desc) {
  TensorRecord r;
  r.name = name;
  r.kind = TensorKind::kInput;
  r.desc = std::move(desc);
  return add_tensor(std::move(r));
}

TensorId Graph::constant(const std::string& name, TensorDesc desc, std::vector<std::byte> data) {
  if (data.size() != desc.bytes())
    throw GraphError("constant '" + name + "' is " + desc.str() + " (" +
                     std::to_string(desc.bytes()) + " bytes) but was given " +
                     std::to_string(data.size()) + " bytes");
  TensorRecord r;
  r.name = name;
  r.kind = TensorKind::kConstant;
  r.desc = std::move(desc);
  r.data = std::move(data);
  return add_tensor(std::move(r));
}

TensorId Graph::constant(const std::string& name, Shape shape, std::span<const float> values) {
  return constant(name, TensorDesc{std::move(shape), DType::kF32}, copy_bytes(values));
}

TensorId Graph::constant(const std::string& name, Shape shape, std::span<const float> values,
                         DType storage) {
  if (storage == DType::kF32) return constant(name, std::move(shape), values);
  if (storage != DType::kF16)
    throw GraphError("constant '" + name + "': float values cannot be stored as " +
                     dtype_name(storage));
  const std::vector<uint16_t> halves = floats_to_halves(values);
  return constant(name, TensorDesc{std::move(shape), DType::kF16},
                  copy_bytes(std::span<const uint16_t>(halves)));
}

TensorId Graph::constant(const std::string& name, Shape shape, std::span<const int32_t> values) {
  return constant(name, TensorDesc{std::move(shape), DType::kI32}, copy_bytes(values));
}

TensorId Graph::tensor(const std::string& name, TensorDesc desc) {
  TensorRecord r;
  r.name = name;
  r.kind = TensorKind::kDeclared;
  r.desc = std::move(desc);
  return add_tensor(std::move(r));
}

TensorId Graph::view(const std::string& name, TensorId base, int64_t element_offset,
                     TensorDesc desc) {
  check_id(base, "view '" + name + "'");
  const TensorDesc& b = this->desc(base);
  if (b.dtype != desc.dtype)
    throw GraphError("view '" + name + "' is " + dtype_name(desc.dtype) + " but its base '" +
                     tensors_[base.index].name + "' is " + dtype_name(b.dtype));
  if (element_offset < 0 || element_offset + desc.shape.numel() > b.shape.numel())
    throw GraphError("view '" + name + "' covers elements [" + std::to_string(element_offset) +
                     ", " + std::to_string(element_offset + desc.shape.numel()) + ") of '" +
                     tensors_[base.index].name + "', which has only " +
                     std::to_string(b.shape.numel()));
  TensorRecord r;
  r.name = name;
  r.kind = TensorKind::kView;
  r.desc = std::move(desc);
  r.base = base;
  r.byte_offset = static_cast<size_t>(element_offset) * dtype_size(b.dtype);
  return add_tensor(std::move(r));
}

std::vector<TensorId> Graph::add(const std::string& name, std::shared_ptr<const Op> op,
                                 std::vector<TensorId> inputs, std::vector<TensorId> into) {
  if (name.empty()) throw GraphError("a node needs a name");
  if (!op) throw GraphError("node '" + name + "' has no op");
  if (node_names_.count(name)) throw GraphError("two nodes are named '" + name + "'");
  for (size_t i = 0; i < inputs.size(); ++i)
    check_id(inputs[i], "node '" + name + "' input " + std::to_string(i));

  const size_t n_out = op->num_outputs();
  const size_t index = nodes_.size();
  std::vector<TensorId> outputs;
  // Writing into a declared tensor (or a view of one) is how concatenations cost no copy: each
  // producer writes its slice. Inputs and constants are never written: the plan uploads them
  // once, and a node overwriting one would corrupt the next run.
  if (!into.empty()) {
    if (into.size() != n_out)
      throw GraphError("node '" + name + "' (" + op->type() + ") has " + std::to_string(n_out) +
                       " outputs but was given " + std::to_string(into.size()) + " to write into");
    for (TensorId t : into) {
      check_id(t, "node '" + name + "' output");
      const TensorRecord& r = tensors_[t.index];
      auto [root_id, offset] = root(t);
      (void)offset;
      const TensorKind root_kind = tensors_[root_id.index].kind;
      if ((r.kind != TensorKind::kDeclared && r.kind != TensorKind::kView) ||
          root_kind == TensorKind::kInput || root_kind == TensorKind::kConstant)
        throw GraphError("node '" + name + "' cannot write into '" + r.name + "', a " +
                         kind_name(r.kind) +
                         (r.kind == TensorKind::kView ? " of a constant or input" : "") +
                         "; only declared tensors and their views can be written");
      outputs.push_back(t);
    }
  } else {
    for (size_t i = 0; i < n_out; ++i) {
      TensorRecord r;
      r.name = n_out == 1 ? name : name + ":" + std::to_string(i);
      r.kind = TensorKind::kNodeOutput;
      r.producer = static_cast<int>(index);
      outputs.push_back(add_tensor(std::move(r)));
    }
  }
  node_names_[name] = index;
  nodes_.push_back(NodeRecord{name, std::move(op), std::move(inputs), outputs, stage_});
  return outputs;
}

TensorId Graph::add1(const std::string& name, std::shared_ptr<const Op> op,
                     std::vector<TensorId> inputs, std::vector<TensorId> into) {
  auto outs = add(name, std::move(op), std::move(inputs), std::move(into));
  if (outs.size() != 1)
    throw GraphError("node '" + name + "' has " + std::to_string(outs.size()) +
                     " outputs; use add() for ops with several");
  return outs[0];
}

void Graph::output(const std::string& name, TensorId t) {
  check_id(t, "output '" + name + "'");
  if (outputs_.count(name)) throw GraphError("two outputs are named '" + name + "'");
  outputs_[name] = t;
}

const TensorRecord& Graph::tensor_record(TensorId t) const {
  check_id(t, "tensor lookup");
  return tensors_[t.index];
}

// Views can be views of views; memory belongs to the root, so placement and hazards are tracked
// there with the accumulated byte offset.
std::pair<TensorId, size_t> Graph::root(TensorId t) const {
  size_t offset = 0;
  while (tensors_.at(t.index).kind == TensorKind::kView) {
    offset += tensors_[t.index].byte_offset;
    t = tensors_[t.index].base;
  }
  return {t, offset};
}

std::optional<TensorId> Graph::find(const std::string& name) const {
  auto it = names_.find(name);
  if (it == names_.end()) return std::nullopt;
  return it->second;
}

void Graph::release_constant_data() {
  for (TensorRecord& r : tensors_)
    std::vector<std::byte>().swap(r.data);
}

// Inference runs lazily and in node order: builders ask for a tensor's shape while they are still
// adding nodes (to size the next layer), and a node's inputs are always earlier tensors, so
// inferring up to its producer is enough and each node is inferred once.
const TensorDesc& Graph::desc(TensorId t) const {
  check_id(t, "shape lookup");
  const TensorRecord& r = tensors_[t.index];
  if (r.kind == TensorKind::kNodeOutput) {
    while (inferred_ <= static_cast<size_t>(r.producer))
      infer_node(inferred_);
  }
  return *inferred_desc_[t.index];
}

void Graph::infer_all() const {
  while (inferred_ < nodes_.size())
    infer_node(inferred_);
}

void Graph::infer_node(size_t index) const {
  const NodeRecord& n = nodes_[index];
  const std::string where = "node '" + n.name + "' (" + n.op->type() + "): ";
  std::vector<TensorDesc> in;
  for (TensorId t : n.inputs)
    in.push_back(desc(t));
  std::vector<TensorDesc> out;
  // Ops throw plain std::invalid_argument naming the input; the node's name is added here, where
  // it is known, so that every shape error says which node of a large graph failed.
  try {
    out = n.op->infer(in);
  } catch (const std::exception& e) {
    throw GraphError(where + e.what());
  }
  if (out.size() != n.outputs.size())
    throw GraphError(where + "inferred " + std::to_string(out.size()) + " outputs, expected " +
                     std::to_string(n.outputs.size()));
  for (size_t i = 0; i < out.size(); ++i) {
    const TensorRecord& r = tensors_[n.outputs[i].index];
    check_desc(r.name, out[i]);
    if (r.kind == TensorKind::kNodeOutput) {
      inferred_desc_[n.outputs[i].index] = out[i];
    } else if (*r.desc != out[i]) {
      throw GraphError(where + "output " + std::to_string(i) + " is " + out[i].str() +
                       " but the tensor '" + r.name + "' it writes into is " + r.desc->str());
    }
  }
  inferred_ = index + 1;
}

}  // namespace pvn3d
