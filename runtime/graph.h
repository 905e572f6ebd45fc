// Graph: the description of a computation, independent of any device. Tensors are inputs (set per
// run), constants (weights, uploaded once), declared tensors (written by nodes, read by later
// nodes), node outputs, and views (a typed window into another tensor's memory, used to let
// producers write straight into their slice of a concatenation).
//
// Shapes are inferred lazily, node by node, the first time anyone asks (desc(), or compiling a
// Plan). A shape error names the node, its op and the input at fault.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/op.h"
#include "runtime/tensor.h"

namespace pvn3d {

enum class TensorKind { kInput, kConstant, kDeclared, kNodeOutput, kView };

struct TensorRecord {
  std::string name;
  TensorKind kind = TensorKind::kDeclared;
  std::optional<TensorDesc> desc;  // empty for node outputs until their node is inferred
  int producer = -1;               // node index for node outputs
  TensorId base;                   // views: the tensor viewed
  size_t byte_offset = 0;          // views: offset into base
  std::vector<std::byte> data;     // constants
};

struct NodeRecord {
  std::string name;
  std::shared_ptr<const Op> op;
  std::vector<TensorId> inputs;
  std::vector<TensorId> outputs;
  std::string stage;  // the stage tag current when the node was added (Graph::set_stage)
};

class Graph {
 public:
  TensorId input(const std::string& name, TensorDesc desc);
  TensorId constant(const std::string& name, TensorDesc desc, std::vector<std::byte> data);
  TensorId constant(const std::string& name, Shape shape, std::span<const float> values);
  // `values` stored as `storage`: kF32 as they are, kF16 rounded to half (runtime/half.h).
  TensorId constant(const std::string& name, Shape shape, std::span<const float> values,
                    DType storage);
  TensorId constant(const std::string& name, Shape shape, std::span<const int32_t> values);
  // A tensor that nodes write through `into` (or through views of it).
  TensorId tensor(const std::string& name, TensorDesc desc);
  // `desc` laid over `base`'s memory starting at element `element_offset` of base.
  TensorId view(const std::string& name, TensorId base, int64_t element_offset, TensorDesc desc);

  // Adds a node. Outputs are new tensors named after the node ("name" for one output, "name:i"
  // for several) unless `into` names existing declared tensors or views to write.
  std::vector<TensorId> add(const std::string& name, std::shared_ptr<const Op> op,
                            std::vector<TensorId> inputs, std::vector<TensorId> into = {});
  TensorId add1(const std::string& name, std::shared_ptr<const Op> op, std::vector<TensorId> inputs,
                std::vector<TensorId> into = {});

  // Tags every node added from now on with `stage` ("preprocess", "network", "voting", ...), so
  // that profiles can sum the time per stage without relying on node names. Empty by default.
  void set_stage(std::string stage) { stage_ = std::move(stage); }

  // Makes `t` readable after a run under `name`.
  void output(const std::string& name, TensorId t);

  // The inferred description of `t`; runs inference up to its producer. Throws GraphError.
  const TensorDesc& desc(TensorId t) const;
  void infer_all() const;

  size_t num_nodes() const { return nodes_.size(); }
  const NodeRecord& node(size_t i) const { return nodes_.at(i); }
  size_t num_tensors() const { return tensors_.size(); }
  const TensorRecord& tensor_record(TensorId t) const;
  const std::map<std::string, TensorId>& outputs() const { return outputs_; }
  // The tensor that owns the memory of `t` (t itself unless it is a view) and t's byte offset in
  // it.
  std::pair<TensorId, size_t> root(TensorId t) const;
  std::optional<TensorId> find(const std::string& name) const;
  // Frees the host copy of every constant (a Plan does this once they are on the device).
  void release_constant_data();

 private:
  TensorId add_tensor(TensorRecord record);
  void check_id(TensorId t, const std::string& what) const;
  void infer_node(size_t index) const;

  std::vector<TensorRecord> tensors_;
  std::vector<NodeRecord> nodes_;
  std::map<std::string, TensorId> names_;
  std::map<std::string, size_t> node_names_;
  std::map<std::string, TensorId> outputs_;
  std::string stage_;
  // Inference state: nodes [0, inferred_) have their output descriptions. Mutable because
  // inference is a cache of what the nodes already determine.
  mutable size_t inferred_ = 0;
  mutable std::vector<std::optional<TensorDesc>> inferred_desc_;
};

}  // namespace pvn3d
