#include "core/export/onnx_graph.h"

#include <algorithm>
#include <deque>
#include <map>
#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/export/onnx_ops.h"

namespace xrl::exports {

struct OnnxGraph::Step {
  OnnxNodeParams p;
  std::string label;    // "node 'name' (op Gemm)"
  std::string op_type;  // "Gemm"
  std::vector<int> in;  // value numbers; -1 for an omitted optional input
  int out = 0;
};

// One evaluation's values and argument list, reused by later evaluations.
struct OnnxGraph::Workspace {
  std::vector<OnnxTensor> live;  // indexed by value; only non-constant values are used
  std::vector<const OnnxTensor*> args;
};

struct OnnxGraph::Pool {
  std::mutex mu;
  std::vector<std::unique_ptr<Workspace>> free;  // guarded by mu
};

namespace {

absl::Status Invalid(const std::string& where, absl::string_view problem) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", problem));
}

// The inputs an op may leave empty ("" in the model).
bool IsOptionalInput(OnnxOp op, int j) {
  switch (op) {
    case OnnxOp::kGemm:
      return j == 2;
    case OnnxOp::kClip:
      return j > 0;
    case OnnxOp::kSlice:
      return j >= 3;
    case OnnxOp::kSqueeze:
    case OnnxOp::kReduceLogSumExp:
    case OnnxOp::kReduceMax:
    case OnnxOp::kReduceMean:
    case OnnxOp::kReduceSum:
      return j == 1;
    default:
      return false;
  }
}

// Ops that only move or relabel values, through which an ArgMax's result is traced back.
bool IsPassThrough(OnnxOp op) {
  return op == OnnxOp::kCast || op == OnnxOp::kReshape || op == OnnxOp::kFlatten ||
         op == OnnxOp::kSqueeze || op == OnnxOp::kUnsqueeze || op == OnnxOp::kIdentity;
}

bool IsArithmetic(OnnxOp op) {
  return op == OnnxOp::kAdd || op == OnnxOp::kSub || op == OnnxOp::kMul || op == OnnxOp::kDiv ||
         op == OnnxOp::kPow || op == OnnxOp::kNeg || op == OnnxOp::kAbs;
}

OnnxActivation ActivationOf(OnnxOp op) {
  switch (op) {
    case OnnxOp::kTanh:
      return OnnxActivation::kTanh;
    case OnnxOp::kRelu:
      return OnnxActivation::kRelu;
    case OnnxOp::kSigmoid:
      return OnnxActivation::kSigmoid;
    default:
      return OnnxActivation::kNone;
  }
}

}  // namespace

// Compile's phases, in order: Values (initializers, the input), Nodes, Sort, ChooseOutput,
// Fold (prune, evaluate once, fold constants), Fuse.
class OnnxGraphCompiler {
 public:
  OnnxGraphCompiler(const onnx::ModelProto& model, int obs_dim)
      : model_(model), obs_dim_(obs_dim) {}

  absl::StatusOr<OnnxGraph> Compile(const OnnxGraphOptions& options) {
    if (absl::Status s = Opset(); !s.ok()) return s;
    if (absl::Status s = Values(); !s.ok()) return s;
    if (absl::Status s = Nodes(); !s.ok()) return s;
    if (absl::Status s = Sort(); !s.ok()) return s;
    if (absl::Status s = ChooseOutput(options); !s.ok()) return s;
    if (absl::Status s = Fold(); !s.ok()) return s;
    Fuse();
    g_.pool_ = std::make_unique<OnnxGraph::Pool>();
    g_.num_model_nodes_ = model_.graph().node_size();
    // The fast path once, so that a fusion error would surface here too.
    std::vector<float> zeros(static_cast<size_t>(obs_dim_), 0.0f);
    std::vector<float> out(static_cast<size_t>(g_.output_size()));
    if (absl::Status s = g_.Run(zeros, out); !s.ok()) return s;
    return std::move(g_);
  }

 private:
  absl::Status Opset() {
    opset_ = -1;
    for (const onnx::OperatorSetIdProto& o : model_.opset_import()) {
      if (o.domain().empty() || o.domain() == "ai.onnx") opset_ = o.version();
    }
    if (opset_ < 7 || opset_ > 21) {
      return absl::InvalidArgumentError(
          absl::StrCat("opset_import: the ai.onnx opset is ",
                       opset_ < 0 ? std::string("missing") : absl::StrCat(opset_),
                       "; opsets 7..21 are supported"));
    }
    if (!model_.has_graph()) return absl::InvalidArgumentError("the model has no graph");
    const onnx::GraphProto& g = model_.graph();
    if (g.node_size() > kMaxOnnxNodes) {
      return absl::InvalidArgumentError(
          absl::StrCat("graph: ", g.node_size(), " nodes exceed the limit ", kMaxOnnxNodes));
    }
    if (g.sparse_initializer_size() > 0) {
      return Invalid(
          absl::StrCat("sparse initializer '", g.sparse_initializer(0).values().name(), "'"),
          "sparse initializers are not supported");
    }
    return absl::OkStatus();
  }

  absl::StatusOr<int> Define(const std::string& name, const std::string& where) {
    if (name.empty()) return Invalid(where, "defines a value with an empty name");
    if (!value_of_.emplace(name, static_cast<int>(g_.is_constant_.size())).second) {
      return Invalid(where, absl::StrCat("value '", name, "' is defined more than once"));
    }
    g_.is_constant_.push_back(false);
    g_.constants_.emplace_back();
    producer_.push_back(-1);
    return static_cast<int>(g_.is_constant_.size()) - 1;
  }

  absl::Status Values() {
    const onnx::GraphProto& g = model_.graph();
    for (const onnx::TensorProto& t : g.initializer()) {
      const std::string where = absl::StrCat("initializer '", t.name(), "'");
      absl::StatusOr<OnnxTensor> tensor = ReadOnnxTensor(t, where);
      if (!tensor.ok()) return tensor.status();
      absl::StatusOr<int> v = Define(t.name(), where);
      if (!v.ok()) return v.status();
      g_.is_constant_[static_cast<size_t>(*v)] = true;
      g_.constants_[static_cast<size_t>(*v)] = *std::move(tensor);
    }
    // The one graph input that is not an initializer (older writers list initializers as
    // inputs).
    const onnx::ValueInfoProto* input = nullptr;
    for (const onnx::ValueInfoProto& in : g.input()) {
      if (value_of_.count(in.name()) > 0) continue;
      if (input != nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("graph inputs '", input->name(), "' and '", in.name(),
                         "': a policy takes exactly one input, the observation"));
      }
      input = &in;
    }
    if (input == nullptr) {
      return absl::InvalidArgumentError("graph: has no input (the observation)");
    }
    const std::string where = absl::StrCat("input '", input->name(), "'");
    if (!input->type().has_tensor_type() ||
        input->type().tensor_type().elem_type() != onnx::TensorProto::FLOAT) {
      const std::string type =
          input->type().has_tensor_type()
              ? onnx::TensorProto_DataType_Name(input->type().tensor_type().elem_type())
              : std::string("not a tensor");
      return Invalid(where,
                     absl::StrCat("has element type ", type, "; observations are float32 (FLOAT)"));
    }
    g_.input_shape_ = {1, obs_dim_};
    if (input->type().tensor_type().has_shape()) {
      const onnx::TensorShapeProto& shape = input->type().tensor_type().shape();
      if (shape.dim_size() != 1 && shape.dim_size() != 2) {
        return Invalid(where, absl::StrCat("has rank ", shape.dim_size(), "; must be [N, ",
                                           obs_dim_, "] or [", obs_dim_, "]"));
      }
      if (shape.dim_size() == 1) g_.input_shape_ = {obs_dim_};
      const onnx::TensorShapeProto::Dimension& width = shape.dim(shape.dim_size() - 1);
      if (width.has_dim_value() && width.dim_value() != obs_dim_) {
        return Invalid(where, absl::StrCat("has width ", width.dim_value(),
                                           "; the environment's observations have ", obs_dim_,
                                           " components (must be equal)"));
      }
      if (shape.dim_size() == 2 && shape.dim(0).has_dim_value() && shape.dim(0).dim_value() != 1) {
        return Invalid(where, absl::StrCat("has a fixed batch size ", shape.dim(0).dim_value(),
                                           "; it must be symbolic or 1"));
      }
    }
    absl::StatusOr<int> v = Define(input->name(), where);
    if (!v.ok()) return v.status();
    g_.input_ = *v;
    return absl::OkStatus();
  }

  // Each node's op, attributes and output; Constant nodes become constants here.
  absl::Status Nodes() {
    const onnx::GraphProto& g = model_.graph();
    steps_.resize(static_cast<size_t>(g.node_size()));
    for (int k = 0; k < g.node_size(); ++k) {
      const onnx::NodeProto& node = g.node(k);
      OnnxGraph::Step& s = steps_[static_cast<size_t>(k)];
      s.op_type = node.op_type();
      s.label = absl::StrCat(
          "node ", node.name().empty() ? absl::StrCat("#", k) : absl::StrCat("'", node.name(), "'"),
          " (op ", node.op_type(), ")");
      if (!node.domain().empty() && node.domain() != "ai.onnx") {
        return Invalid(s.label, absl::StrCat("domain '", node.domain(),
                                             "' is not supported; only ai.onnx ops are"));
      }
      const OnnxOpInfo* info = FindOnnxOp(node.op_type());
      if (info == nullptr) {
        return Invalid(s.label,
                       absl::StrCat("op '", node.op_type(),
                                    "' is not supported; supported ops: ", SupportedOnnxOps()));
      }
      absl::StatusOr<OnnxNodeParams> p = ReadOnnxNodeParams(node, *info, opset_);
      if (!p.ok()) return Invalid(s.label, p.status().message());
      s.p = *std::move(p);
      const int max_in = s.p.op == OnnxOp::kClip && opset_ < 11 ? 1 : info->max_inputs;
      if (node.input_size() < info->min_inputs || (max_in >= 0 && node.input_size() > max_in)) {
        return Invalid(s.label, absl::StrCat("has ", node.input_size(), " inputs; the op takes ",
                                             info->min_inputs,
                                             max_in < 0 ? " or more" : absl::StrCat("..", max_in)));
      }
      if (node.output_size() != 1) {
        return Invalid(s.label, absl::StrCat("has ", node.output_size(),
                                             " outputs; exactly one is supported"));
      }
      absl::StatusOr<int> out = Define(node.output(0), s.label);
      if (!out.ok()) return out.status();
      s.out = *out;
      if (s.p.op == OnnxOp::kConstant) {
        g_.is_constant_[static_cast<size_t>(s.out)] = true;
        g_.constants_[static_cast<size_t>(s.out)] = s.p.value;
      }
      producer_[static_cast<size_t>(s.out)] = k;
    }
    return absl::OkStatus();
  }

  // Resolves the inputs and orders the nodes by dependency (Kahn), refusing dangling names and
  // cycles.
  absl::Status Sort() {
    const onnx::GraphProto& g = model_.graph();
    std::vector<int> pending(steps_.size(), 0);
    std::vector<std::vector<int>> users(steps_.size());
    for (int k = 0; k < g.node_size(); ++k) {
      OnnxGraph::Step& s = steps_[static_cast<size_t>(k)];
      for (int j = 0; j < g.node(k).input_size(); ++j) {
        const std::string& name = g.node(k).input(j);
        if (name.empty()) {
          if (!IsOptionalInput(s.p.op, j)) {
            return Invalid(s.label, absl::StrCat("input ", j, " is missing"));
          }
          s.in.push_back(-1);
          continue;
        }
        const auto v = value_of_.find(name);
        if (v == value_of_.end()) {
          return Invalid(s.label, absl::StrCat("input '", name,
                                               "' is neither a graph input, an initializer nor "
                                               "another node's output"));
        }
        s.in.push_back(v->second);
        const int p = producer_[static_cast<size_t>(v->second)];
        if (p >= 0) {
          ++pending[static_cast<size_t>(k)];
          users[static_cast<size_t>(p)].push_back(k);
        }
      }
    }
    std::deque<int> ready;
    for (size_t k = 0; k < steps_.size(); ++k) {
      if (pending[k] == 0) ready.push_back(static_cast<int>(k));
    }
    while (!ready.empty()) {
      const int k = ready.front();
      ready.pop_front();
      order_.push_back(k);
      for (int u : users[static_cast<size_t>(k)]) {
        if (--pending[static_cast<size_t>(u)] == 0) ready.push_back(u);
      }
    }
    if (order_.size() != steps_.size()) {
      for (size_t k = 0; k < steps_.size(); ++k) {
        if (pending[k] > 0) {
          return Invalid(steps_[k].label, "is on a cycle (its inputs depend on its output)");
        }
      }
    }
    return absl::OkStatus();
  }

  absl::Status ChooseOutput(const OnnxGraphOptions& options) {
    const onnx::GraphProto& g = model_.graph();
    if (g.output_size() == 0) return absl::InvalidArgumentError("graph: has no output");
    std::vector<std::string> names;
    for (const onnx::ValueInfoProto& o : g.output()) names.push_back(o.name());
    g_.graph_outputs_ = names;
    g_.output_ = options.output.empty() ? names[0] : options.output;
    if (std::find(names.begin(), names.end(), g_.output_) == names.end()) {
      return absl::InvalidArgumentError(absl::StrCat("output '", g_.output_,
                                                     "' is not a graph output; the graph's "
                                                     "outputs: ",
                                                     absl::StrJoin(names, ", ")));
    }
    const auto out = value_of_.find(g_.output_);
    if (out == value_of_.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("output '", g_.output_, "' is not computed by any node"));
    }
    int v = out->second;
    if (options.scores_behind_argmax) {
      int w = v;
      while (Producer(w) != nullptr && IsPassThrough(Producer(w)->p.op) &&
             Producer(w)->in[0] >= 0) {
        w = Producer(w)->in[0];
      }
      if (Producer(w) != nullptr && Producer(w)->p.op == OnnxOp::kArgMax) {
        w = Producer(w)->in[0];
        if (Producer(w) != nullptr && Producer(w)->p.op == OnnxOp::kSoftmax) {
          w = Producer(w)->in[0];
        }
        v = w;
        g_.follows_argmax_ = true;
      }
    }
    g_.output_value_ = v;
    if (Producer(v) != nullptr) g_.output_producer_ = Producer(v)->op_type;
    return absl::OkStatus();
  }

  const OnnxGraph::Step* Producer(int v) const {
    const int p = producer_[static_cast<size_t>(v)];
    return p < 0 ? nullptr : &steps_[static_cast<size_t>(p)];
  }

  // Keeps the nodes the output needs, evaluates them once on a zero observation (every shape
  // check happens here) and turns every node that does not depend on the observation into a
  // constant.
  absl::Status Fold() {
    std::vector<bool> needed(g_.is_constant_.size(), false);
    needed[static_cast<size_t>(g_.output_value_)] = true;
    for (auto k = order_.rbegin(); k != order_.rend(); ++k) {
      const OnnxGraph::Step& s = steps_[static_cast<size_t>(*k)];
      if (!needed[static_cast<size_t>(s.out)]) continue;
      for (int v : s.in) {
        if (v >= 0) needed[static_cast<size_t>(v)] = true;
      }
    }
    sample_.resize(g_.is_constant_.size());
    OnnxTensor& x = sample_[static_cast<size_t>(g_.input_)];
    x.shape = g_.input_shape_;
    x.f.assign(static_cast<size_t>(obs_dim_), 0.0f);
    auto get = [&](int v) -> const OnnxTensor* {
      if (v < 0) return nullptr;
      return g_.is_constant_[static_cast<size_t>(v)] ? &g_.constants_[static_cast<size_t>(v)]
                                                     : &sample_[static_cast<size_t>(v)];
    };
    std::vector<const OnnxTensor*> args;
    for (int k : order_) {
      OnnxGraph::Step& s = steps_[static_cast<size_t>(k)];
      if (!needed[static_cast<size_t>(s.out)] || g_.is_constant_[static_cast<size_t>(s.out)]) {
        continue;
      }
      bool dynamic = false;
      args.clear();
      for (size_t j = 0; j < s.in.size(); ++j) {
        const int v = s.in[j];
        const bool constant = v < 0 || g_.is_constant_[static_cast<size_t>(v)];
        if (!constant && IsStaticOnnxInput(s.p.op, static_cast<int>(j))) {
          const bool gather = s.p.op == OnnxOp::kGather || s.p.op == OnnxOp::kGatherElements;
          return Invalid(s.label,
                         absl::StrCat("input ", j,
                                      " (a shape, axes, bounds or indices) depends on the "
                                      "observation; it must be computable from constants and "
                                      "shapes",
                                      gather ? " (indices chosen per observation, as where a "
                                               "log-probability is gathered at the chosen action, "
                                               "are not supported: read the policy from its "
                                               "action or logits output)"
                                             : ""));
        }
        // Shape reads only its input's shape, which is fixed.
        if (!constant && s.p.op != OnnxOp::kShape) dynamic = true;
        args.push_back(get(v));
      }
      OnnxTensor result;
      if (absl::Status st = EvalOnnxOp(s.p, args, &result); !st.ok()) {
        return Invalid(s.label, st.message());
      }
      if (!dynamic) {
        g_.is_constant_[static_cast<size_t>(s.out)] = true;
        g_.constants_[static_cast<size_t>(s.out)] = std::move(result);
        continue;
      }
      if (result.is_int && IsArithmetic(s.p.op)) {
        return Invalid(s.label,
                       "INT64 arithmetic on values that depend on the observation is not "
                       "supported (only on constants and shapes)");
      }
      sample_[static_cast<size_t>(s.out)] = std::move(result);
      run_.push_back(std::move(s));
    }
    const OnnxTensor& y = *get(g_.output_value_);
    g_.output_shape_ = y.shape;
    g_.output_is_int_ = y.is_int;
    return absl::OkStatus();
  }

  // MatMul + Add(constant bias) -> MatMul with a bias; Gemm/MatMul + Tanh/Relu/Sigmoid -> one
  // step. A value is fused away only when its one reader is the next op and it is not the
  // output; the fused step computes the same float operations in the same order.
  void Fuse() {
    std::vector<int> uses(g_.is_constant_.size(), 0);
    for (const OnnxGraph::Step& s : run_) {
      for (int v : s.in) {
        if (v >= 0) ++uses[static_cast<size_t>(v)];
      }
    }
    ++uses[static_cast<size_t>(g_.output_value_)];
    std::vector<int> writer(g_.is_constant_.size(), -1);
    std::vector<bool> removed(run_.size(), false);
    for (size_t k = 0; k < run_.size(); ++k) {
      OnnxGraph::Step& s = run_[k];
      const auto fusable_producer = [&](int v) -> OnnxGraph::Step* {
        if (v < 0 || uses[static_cast<size_t>(v)] != 1) return nullptr;
        const int w = writer[static_cast<size_t>(v)];
        return w < 0 ? nullptr : &run_[static_cast<size_t>(w)];
      };
      if (s.p.op == OnnxOp::kAdd) {
        for (int j = 0; j < 2; ++j) {
          OnnxGraph::Step* mm = fusable_producer(s.in[static_cast<size_t>(j)]);
          const int bias = s.in[static_cast<size_t>(1 - j)];
          if (mm == nullptr || mm->p.op != OnnxOp::kMatMul || mm->p.matmul_bias ||
              mm->p.activation != OnnxActivation::kNone ||
              !g_.is_constant_[static_cast<size_t>(bias)] ||
              g_.constants_[static_cast<size_t>(bias)].is_int ||
              sample_[static_cast<size_t>(s.out)].shape !=
                  sample_[static_cast<size_t>(mm->out)].shape) {
            continue;
          }
          mm->in.push_back(bias);
          mm->p.matmul_bias = true;
          mm->out = s.out;
          writer[static_cast<size_t>(s.out)] =
              writer[static_cast<size_t>(s.in[static_cast<size_t>(j)])];
          removed[k] = true;
          break;
        }
      } else if (ActivationOf(s.p.op) != OnnxActivation::kNone) {
        OnnxGraph::Step* mm = fusable_producer(s.in[0]);
        if (mm != nullptr && (mm->p.op == OnnxOp::kMatMul || mm->p.op == OnnxOp::kGemm) &&
            mm->p.activation == OnnxActivation::kNone) {
          mm->p.activation = ActivationOf(s.p.op);
          mm->label = absl::StrCat(mm->label, " fused with ", s.label);
          mm->out = s.out;
          writer[static_cast<size_t>(s.out)] = writer[static_cast<size_t>(s.in[0])];
          removed[k] = true;
        }
      }
      if (!removed[k]) writer[static_cast<size_t>(s.out)] = static_cast<int>(k);
    }
    for (size_t k = 0; k < run_.size(); ++k) {
      if (!removed[k]) g_.steps_.push_back(std::move(run_[k]));
    }
  }

  const onnx::ModelProto& model_;
  const int obs_dim_;
  int64_t opset_ = -1;
  OnnxGraph g_;
  std::map<std::string, int> value_of_;
  std::vector<int> producer_;           // by value: the node index writing it, -1 for none
  std::vector<OnnxGraph::Step> steps_;  // by node index
  std::vector<int> order_;              // node indices in dependency order
  std::vector<OnnxTensor> sample_;      // by value: the zero observation's values
  std::vector<OnnxGraph::Step> run_;    // the steps left after folding, in order
};

OnnxGraph::OnnxGraph() = default;
OnnxGraph::OnnxGraph(OnnxGraph&&) noexcept = default;
OnnxGraph& OnnxGraph::operator=(OnnxGraph&&) noexcept = default;
OnnxGraph::~OnnxGraph() = default;

absl::StatusOr<OnnxGraph> OnnxGraph::Compile(const onnx::ModelProto& model, int obs_dim,
                                             const OnnxGraphOptions& options) {
  return OnnxGraphCompiler(model, obs_dim).Compile(options);
}

int OnnxGraph::num_run_steps() const { return static_cast<int>(steps_.size()); }

bool OnnxGraph::RunsOp(std::string_view op_type) const {
  return std::any_of(steps_.begin(), steps_.end(),
                     [&](const Step& s) { return s.op_type == op_type; });
}

int64_t OnnxGraph::output_size() const {
  int64_t n = 1;
  for (int64_t d : output_shape_) n *= d;
  return n;
}

const OnnxTensor& OnnxGraph::Value(const Workspace& ws, int v) const {
  return is_constant_[static_cast<size_t>(v)] ? constants_[static_cast<size_t>(v)]
                                              : ws.live[static_cast<size_t>(v)];
}

template <typename F>
absl::Status OnnxGraph::Evaluate(std::span<const float> obs, F f) const {
  std::unique_ptr<Workspace> ws;
  {
    std::lock_guard<std::mutex> lock(pool_->mu);
    if (!pool_->free.empty()) {
      ws = std::move(pool_->free.back());
      pool_->free.pop_back();
    }
  }
  if (ws == nullptr) {
    ws = std::make_unique<Workspace>();
    ws->live.resize(is_constant_.size());
  }
  OnnxTensor& x = ws->live[static_cast<size_t>(input_)];
  x.shape = input_shape_;
  x.f.assign(obs.begin(), obs.end());
  absl::Status status;
  for (const Step& s : steps_) {
    ws->args.clear();
    for (int v : s.in) ws->args.push_back(v < 0 ? nullptr : &Value(*ws, v));
    status = EvalOnnxOp(s.p, ws->args, &ws->live[static_cast<size_t>(s.out)]);
    if (!status.ok()) {
      status = Invalid(s.label, status.message());
      break;
    }
  }
  if (status.ok()) f(Value(*ws, output_value_));
  std::lock_guard<std::mutex> lock(pool_->mu);
  pool_->free.push_back(std::move(ws));
  return status;
}

absl::Status OnnxGraph::Run(std::span<const float> obs, std::span<float> out) const {
  if (static_cast<int64_t>(obs.size()) != input_shape_.back() ||
      static_cast<int64_t>(out.size()) != output_size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "Run: ", obs.size(), " observation and ", out.size(), " output values; the graph takes ",
        input_shape_.back(), " and gives ", output_size()));
  }
  return Evaluate(obs, [&](const OnnxTensor& y) {
    if (y.is_int) {
      for (size_t k = 0; k < out.size(); ++k) out[k] = static_cast<float>(y.i[k]);
    } else {
      std::copy(y.f.begin(), y.f.end(), out.begin());
    }
  });
}

absl::StatusOr<OnnxTensor> OnnxGraph::Run(std::span<const float> obs) const {
  if (static_cast<int64_t>(obs.size()) != input_shape_.back()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "Run: ", obs.size(), " observation values; the graph takes ", input_shape_.back()));
  }
  OnnxTensor t;
  if (absl::Status s = Evaluate(obs, [&](const OnnxTensor& y) { t = y; }); !s.ok()) return s;
  return t;
}

}  // namespace xrl::exports
