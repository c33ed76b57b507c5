#include "core/export/onnx_graph.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace xrl::exports {
namespace {

enum class Op {
  kGemm,
  kMatMul,
  kAdd,
  kSub,
  kMul,
  kDiv,
  kTanh,
  kRelu,
  kSigmoid,
  kSoftmax,
  kLogSoftmax,
  kArgMax,
  kFlatten,
  kReshape,
  kIdentity,
  kClip,
  kConcat,
};

struct OpInfo {
  const char* name;
  Op op;
  int min_inputs;
  int max_inputs;  // -1: any number
  std::vector<const char*> attributes;
};

const std::vector<OpInfo>& Ops() {
  static const std::vector<OpInfo> ops = {
      {"Gemm", Op::kGemm, 2, 3, {"alpha", "beta", "transA", "transB"}},
      {"MatMul", Op::kMatMul, 2, 2, {}},
      {"Add", Op::kAdd, 2, 2, {}},
      {"Sub", Op::kSub, 2, 2, {}},
      {"Mul", Op::kMul, 2, 2, {}},
      {"Div", Op::kDiv, 2, 2, {}},
      {"Tanh", Op::kTanh, 1, 1, {}},
      {"Relu", Op::kRelu, 1, 1, {}},
      {"Sigmoid", Op::kSigmoid, 1, 1, {}},
      {"Softmax", Op::kSoftmax, 1, 1, {"axis"}},
      {"LogSoftmax", Op::kLogSoftmax, 1, 1, {"axis"}},
      {"ArgMax", Op::kArgMax, 1, 1, {"axis", "keepdims", "select_last_index"}},
      {"Flatten", Op::kFlatten, 1, 1, {"axis"}},
      {"Reshape", Op::kReshape, 2, 2, {"allowzero"}},
      {"Identity", Op::kIdentity, 1, 1, {}},
      {"Clip", Op::kClip, 1, 3, {"min", "max"}},
      {"Concat", Op::kConcat, 1, -1, {"axis"}},
  };
  return ops;
}

std::string SupportedOps() {
  std::vector<std::string> names;
  for (const OpInfo& o : Ops()) names.emplace_back(o.name);
  return absl::StrJoin(names, ", ");
}

absl::Status Invalid(const std::string& where, const std::string& problem) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", problem));
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  return absl::StrCat("[", absl::StrJoin(shape, ", "), "]");
}

// The element count of `shape`, or an error when a dimension is negative or the count exceeds
// kMaxOnnxTensorElements (checked as it grows, so no overflow).
absl::StatusOr<int64_t> CheckedSize(const std::vector<int64_t>& shape) {
  if (static_cast<int>(shape.size()) > kMaxOnnxRank) {
    return absl::InvalidArgumentError(
        absl::StrCat("rank ", shape.size(), " exceeds the limit ", kMaxOnnxRank));
  }
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) return absl::InvalidArgumentError(absl::StrCat("negative dimension ", d));
    if (d != 0 && n > kMaxOnnxTensorElements / d) {
      return absl::InvalidArgumentError(absl::StrCat("shape ", ShapeText(shape), " has more than ",
                                                     kMaxOnnxTensorElements, " elements"));
    }
    n *= d;
  }
  if (n > kMaxOnnxTensorElements) {
    return absl::InvalidArgumentError(absl::StrCat("shape ", ShapeText(shape), " has more than ",
                                                   kMaxOnnxTensorElements, " elements"));
  }
  return n;
}

int64_t Product(const std::vector<int64_t>& shape, size_t begin, size_t end) {
  int64_t n = 1;
  for (size_t k = begin; k < end; ++k) n *= shape[k];
  return n;
}

// `axis` in [-rank, rank - 1] as a non-negative index.
absl::StatusOr<int> NormalisedAxis(int64_t axis, int rank) {
  const int64_t hi = rank;
  if (axis < -hi || axis >= hi) {
    return absl::InvalidArgumentError(absl::StrCat("axis = ", axis, " is out of range for rank ",
                                                   rank, ": must be in ", -hi, "..", hi - 1));
  }
  return static_cast<int>(axis < 0 ? axis + hi : axis);
}

absl::StatusOr<OnnxTensor> ReadInitializer(const onnx::TensorProto& t) {
  const std::string where = absl::StrCat("initializer '", t.name(), "'");
  if (t.data_location() == onnx::TensorProto::EXTERNAL) {
    return Invalid(where, "external data is not supported; store the weights inside the model");
  }
  OnnxTensor out;
  out.shape.assign(t.dims().begin(), t.dims().end());
  absl::StatusOr<int64_t> n = CheckedSize(out.shape);
  if (!n.ok()) return Invalid(where, std::string(n.status().message()));
  const size_t count = static_cast<size_t>(*n);
  if (t.data_type() == onnx::TensorProto::FLOAT) {
    out.f.resize(count);
    if (!t.raw_data().empty()) {
      if (t.raw_data().size() != count * sizeof(float)) {
        return Invalid(where, absl::StrCat("raw_data has ", t.raw_data().size(), " bytes; shape ",
                                           ShapeText(out.shape), " needs ", count * sizeof(float)));
      }
      // ONNX stores raw data little-endian, as every platform xrl builds on.
      std::memcpy(out.f.data(), t.raw_data().data(), t.raw_data().size());
    } else if (static_cast<size_t>(t.float_data_size()) == count) {
      std::copy(t.float_data().begin(), t.float_data().end(), out.f.begin());
    } else {
      return Invalid(where, absl::StrCat("has ", t.float_data_size(), " float values; shape ",
                                         ShapeText(out.shape), " needs ", count));
    }
    return out;
  }
  if (t.data_type() == onnx::TensorProto::INT64) {
    out.is_int = true;
    out.i.resize(count);
    if (!t.raw_data().empty()) {
      if (t.raw_data().size() != count * sizeof(int64_t)) {
        return Invalid(where, absl::StrCat("raw_data has ", t.raw_data().size(), " bytes; shape ",
                                           ShapeText(out.shape), " needs ", count * 8));
      }
      std::memcpy(out.i.data(), t.raw_data().data(), t.raw_data().size());
    } else if (static_cast<size_t>(t.int64_data_size()) == count) {
      std::copy(t.int64_data().begin(), t.int64_data().end(), out.i.begin());
    } else {
      return Invalid(where, absl::StrCat("has ", t.int64_data_size(), " int64 values; shape ",
                                         ShapeText(out.shape), " needs ", count));
    }
    return out;
  }
  return Invalid(where,
                 absl::StrCat("has data type ", onnx::TensorProto_DataType_Name(t.data_type()),
                              "; only FLOAT (and INT64 for Reshape shapes) is supported"));
}

float Sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

struct OnnxGraph::Step {
  Op op;
  std::string label;    // "node 'name' (op Gemm)"
  std::vector<int> in;  // value numbers; -1 for an omitted optional input
  int out = 0;
  int64_t axis = 0;
  bool keepdims = true;
  bool select_last = false;
  bool allowzero = false;
  bool trans_a = false;
  bool trans_b = false;
  bool legacy_softmax = false;  // opset < 13: coerce to 2-D at axis
  bool legacy_clip = false;     // opset < 11: bounds are attributes
  float alpha = 1.0f;
  float beta = 1.0f;
  float clip_min = std::numeric_limits<float>::lowest();
  float clip_max = std::numeric_limits<float>::max();
};

namespace {

// Reads the attributes of `node` into `step`, refusing any the op does not define and any of the
// wrong type.
absl::Status ReadAttributes(const onnx::NodeProto& node, const OpInfo& info,
                            OnnxGraph::Step* step) {
  for (const onnx::AttributeProto& a : node.attribute()) {
    const bool known = std::any_of(info.attributes.begin(), info.attributes.end(),
                                   [&](const char* n) { return a.name() == n; });
    if (!known) {
      return Invalid(step->label, absl::StrCat("attribute '", a.name(), "' is not supported"));
    }
    const bool is_float =
        a.name() == "alpha" || a.name() == "beta" || a.name() == "min" || a.name() == "max";
    const onnx::AttributeProto::AttributeType want =
        is_float ? onnx::AttributeProto::FLOAT : onnx::AttributeProto::INT;
    if (a.type() != want) {
      return Invalid(step->label, absl::StrCat("attribute '", a.name(), "' must be ",
                                               is_float ? "a float" : "an int"));
    }
    if (a.name() == "alpha") step->alpha = a.f();
    if (a.name() == "beta") step->beta = a.f();
    if (a.name() == "min") step->clip_min = a.f();
    if (a.name() == "max") step->clip_max = a.f();
    if (a.name() == "transA") step->trans_a = a.i() != 0;
    if (a.name() == "transB") step->trans_b = a.i() != 0;
    if (a.name() == "axis") step->axis = a.i();
    if (a.name() == "keepdims") step->keepdims = a.i() != 0;
    if (a.name() == "select_last_index") step->select_last = a.i() != 0;
    if (a.name() == "allowzero") step->allowzero = a.i() != 0;
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<int64_t>> BroadcastShape(const std::vector<int64_t>& a,
                                                    const std::vector<int64_t>& b) {
  const size_t rank = std::max(a.size(), b.size());
  std::vector<int64_t> out(rank);
  for (size_t k = 0; k < rank; ++k) {
    const int64_t da = k < rank - a.size() ? 1 : a[k - (rank - a.size())];
    const int64_t db = k < rank - b.size() ? 1 : b[k - (rank - b.size())];
    if (da != db && da != 1 && db != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("shapes ", ShapeText(a), " and ", ShapeText(b), " do not broadcast"));
    }
    out[k] = da == 1 ? db : da;
  }
  return out;
}

// Strides of `shape` seen as broadcast to `out` (0 along broadcast dimensions).
std::vector<int64_t> BroadcastStrides(const std::vector<int64_t>& shape,
                                      const std::vector<int64_t>& out) {
  std::vector<int64_t> strides(out.size(), 0);
  int64_t stride = 1;
  for (size_t k = shape.size(); k-- > 0;) {
    const size_t o = k + (out.size() - shape.size());
    strides[o] = shape[k] == 1 ? 0 : stride;
    stride *= shape[k];
  }
  return strides;
}

float Apply(Op op, float x, float y) {
  switch (op) {
    case Op::kAdd:
      return x + y;
    case Op::kSub:
      return x - y;
    case Op::kMul:
      return x * y;
    default:
      return x / y;
  }
}

absl::StatusOr<OnnxTensor> Binary(Op op, const OnnxTensor& a, const OnnxTensor& b) {
  absl::StatusOr<std::vector<int64_t>> shape = BroadcastShape(a.shape, b.shape);
  if (!shape.ok()) return shape.status();
  absl::StatusOr<int64_t> n = CheckedSize(*shape);
  if (!n.ok()) return n.status();
  OnnxTensor out;
  out.shape = *shape;
  out.f.resize(static_cast<size_t>(*n));
  if (a.shape == b.shape) {
    for (size_t k = 0; k < out.f.size(); ++k) out.f[k] = Apply(op, a.f[k], b.f[k]);
    return out;
  }
  const std::vector<int64_t> sa = BroadcastStrides(a.shape, out.shape);
  const std::vector<int64_t> sb = BroadcastStrides(b.shape, out.shape);
  std::vector<int64_t> index(out.shape.size(), 0);
  int64_t ia = 0, ib = 0;
  for (size_t k = 0; k < out.f.size(); ++k) {
    out.f[k] = Apply(op, a.f[static_cast<size_t>(ia)], b.f[static_cast<size_t>(ib)]);
    // Odometer increment of the output index, moving both input offsets along.
    for (size_t d = out.shape.size(); d-- > 0;) {
      ++index[d];
      ia += sa[d];
      ib += sb[d];
      if (index[d] < out.shape[d]) break;
      ia -= sa[d] * index[d];
      ib -= sb[d] * index[d];
      index[d] = 0;
    }
  }
  return out;
}

absl::StatusOr<OnnxTensor> Gemm(const OnnxGraph::Step& s, const OnnxTensor& a, const OnnxTensor& b,
                                const OnnxTensor* c) {
  if (a.shape.size() != 2 || b.shape.size() != 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("A ", ShapeText(a.shape), " and B ", ShapeText(b.shape), " must both be 2-D"));
  }
  const int64_t m = s.trans_a ? a.shape[1] : a.shape[0];
  const int64_t k = s.trans_a ? a.shape[0] : a.shape[1];
  const int64_t kb = s.trans_b ? b.shape[1] : b.shape[0];
  const int64_t n = s.trans_b ? b.shape[0] : b.shape[1];
  if (k != kb) {
    return absl::InvalidArgumentError(
        absl::StrCat("A ", ShapeText(a.shape), (s.trans_a ? " (transposed)" : ""), " and B ",
                     ShapeText(b.shape), (s.trans_b ? " (transposed)" : ""),
                     " have inner dimensions ", k, " and ", kb, " (must be equal)"));
  }
  OnnxTensor out;
  out.shape = {m, n};
  absl::StatusOr<int64_t> size = CheckedSize(out.shape);
  if (!size.ok()) return size.status();
  const Eigen::Map<const RowMatrix> ma(a.f.data(), a.shape[0], a.shape[1]);
  const Eigen::Map<const RowMatrix> mb(b.f.data(), b.shape[0], b.shape[1]);
  RowMatrix y(m, n);
  if (s.trans_a && s.trans_b) {
    y.noalias() = ma.transpose() * mb.transpose();
  } else if (s.trans_a) {
    y.noalias() = ma.transpose() * mb;
  } else if (s.trans_b) {
    y.noalias() = ma * mb.transpose();
  } else {
    y.noalias() = ma * mb;
  }
  if (s.alpha != 1.0f) y *= s.alpha;
  out.f.assign(y.data(), y.data() + y.size());
  if (c != nullptr) {
    // C broadcasts to [M, N] one way only.
    absl::StatusOr<std::vector<int64_t>> shape = BroadcastShape(c->shape, out.shape);
    if (!shape.ok() || *shape != out.shape) {
      return absl::InvalidArgumentError(
          absl::StrCat("C ", ShapeText(c->shape), " does not broadcast to [", m, ", ", n, "]"));
    }
    const std::vector<int64_t> sc = BroadcastStrides(c->shape, out.shape);
    for (int64_t i = 0; i < m; ++i) {
      for (int64_t j = 0; j < n; ++j) {
        out.f[static_cast<size_t>(i * n + j)] +=
            s.beta * c->f[static_cast<size_t>(i * sc[0] + j * sc[1])];
      }
    }
  }
  return out;
}

absl::StatusOr<OnnxTensor> MatMul(const OnnxTensor& a, const OnnxTensor& b) {
  if (a.shape.empty() || b.shape.empty() || a.shape.size() > 2 || b.shape.size() > 2) {
    return absl::InvalidArgumentError(absl::StrCat("A ", ShapeText(a.shape), " and B ",
                                                   ShapeText(b.shape),
                                                   " must be 1-D or 2-D (batched MatMul is not "
                                                   "supported)"));
  }
  const int64_t m = a.shape.size() == 2 ? a.shape[0] : 1;
  const int64_t k = a.shape.back();
  const int64_t kb = b.shape[0];
  const int64_t n = b.shape.size() == 2 ? b.shape[1] : 1;
  if (k != kb) {
    return absl::InvalidArgumentError(absl::StrCat("A ", ShapeText(a.shape), " and B ",
                                                   ShapeText(b.shape), " have inner dimensions ", k,
                                                   " and ", kb, " (must be equal)"));
  }
  OnnxTensor out;
  if (a.shape.size() == 2) out.shape.push_back(m);
  if (b.shape.size() == 2) out.shape.push_back(n);
  absl::StatusOr<int64_t> size = CheckedSize({m, n});
  if (!size.ok()) return size.status();
  const Eigen::Map<const RowMatrix> ma(a.f.data(), m, k);
  const Eigen::Map<const RowMatrix> mb(b.f.data(), k, n);
  RowMatrix y(m, n);
  y.noalias() = ma * mb;
  out.f.assign(y.data(), y.data() + y.size());
  return out;
}

// (outer, n, inner) of a reduction along `axis`; legacy: n spans every dimension from axis on.
struct Split {
  int64_t outer, n, inner;
};

absl::StatusOr<Split> SplitAt(const std::vector<int64_t>& shape, int64_t axis, bool legacy) {
  absl::StatusOr<int> a = NormalisedAxis(axis, static_cast<int>(shape.size()));
  if (!a.ok()) return a.status();
  const size_t k = static_cast<size_t>(*a);
  if (legacy) return Split{Product(shape, 0, k), Product(shape, k, shape.size()), 1};
  return Split{Product(shape, 0, k), shape[k], Product(shape, k + 1, shape.size())};
}

void Softmax(const Split& sp, bool log, std::vector<float>* v) {
  for (int64_t o = 0; o < sp.outer; ++o) {
    for (int64_t in = 0; in < sp.inner; ++in) {
      auto at = [&](int64_t j) -> float& {
        return (*v)[static_cast<size_t>((o * sp.n + j) * sp.inner + in)];
      };
      float mx = at(0);
      for (int64_t j = 1; j < sp.n; ++j) mx = std::max(mx, at(j));
      float sum = 0.0f;
      for (int64_t j = 0; j < sp.n; ++j) sum += std::exp(at(j) - mx);
      const float log_sum = std::log(sum);
      for (int64_t j = 0; j < sp.n; ++j) {
        at(j) = log ? at(j) - mx - log_sum : std::exp(at(j) - mx) / sum;
      }
    }
  }
}

absl::StatusOr<OnnxTensor> Reshape(const OnnxGraph::Step& s, const OnnxTensor& x,
                                   const OnnxTensor& shape) {
  std::vector<int64_t> out;
  int infer = -1;
  for (size_t k = 0; k < shape.i.size(); ++k) {
    const int64_t d = shape.i[k];
    if (d == -1) {
      if (infer >= 0) return absl::InvalidArgumentError("the shape has more than one -1");
      infer = static_cast<int>(k);
      out.push_back(1);
    } else if (d == 0 && !s.allowzero) {
      if (k >= x.shape.size()) {
        return absl::InvalidArgumentError(absl::StrCat("shape entry ", k, " is 0 but the input ",
                                                       ShapeText(x.shape), " has no such axis"));
      }
      out.push_back(x.shape[k]);
    } else if (d < 0) {
      return absl::InvalidArgumentError(absl::StrCat("shape entry ", k, " = ", d, " is invalid"));
    } else {
      out.push_back(d);
    }
  }
  absl::StatusOr<int64_t> known = CheckedSize(out);
  if (!known.ok()) return known.status();
  if (infer >= 0) {
    if (*known == 0 || x.size() % *known != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("cannot reshape ", ShapeText(x.shape), " to ", ShapeText(shape.i)));
    }
    out[static_cast<size_t>(infer)] = x.size() / *known;
  } else if (*known != x.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot reshape ", ShapeText(x.shape), " to ", ShapeText(shape.i)));
  }
  OnnxTensor y = x;
  y.shape = out;
  return y;
}

absl::StatusOr<OnnxTensor> Concat(int64_t axis, const std::vector<const OnnxTensor*>& xs) {
  const std::vector<int64_t>& first = xs[0]->shape;
  absl::StatusOr<int> a = NormalisedAxis(axis, static_cast<int>(first.size()));
  if (!a.ok()) return a.status();
  const size_t ax = static_cast<size_t>(*a);
  OnnxTensor out;
  out.shape = first;
  out.shape[ax] = 0;
  for (const OnnxTensor* x : xs) {
    bool same = x->shape.size() == first.size() && !x->is_int;
    for (size_t k = 0; same && k < first.size(); ++k) same = k == ax || x->shape[k] == first[k];
    if (!same) {
      return absl::InvalidArgumentError(absl::StrCat("float inputs ", ShapeText(first), " and ",
                                                     ShapeText(x->shape), " differ outside axis ",
                                                     ax));
    }
    out.shape[ax] += x->shape[ax];
  }
  absl::StatusOr<int64_t> n = CheckedSize(out.shape);
  if (!n.ok()) return n.status();
  out.f.reserve(static_cast<size_t>(*n));
  const int64_t outer = Product(first, 0, ax);
  for (int64_t o = 0; o < outer; ++o) {
    for (const OnnxTensor* x : xs) {
      const int64_t block = Product(x->shape, ax, x->shape.size());
      const auto begin = x->f.begin() + static_cast<std::ptrdiff_t>(o * block);
      out.f.insert(out.f.end(), begin, begin + static_cast<std::ptrdiff_t>(block));
    }
  }
  return out;
}

absl::StatusOr<OnnxTensor> ArgMax(const OnnxGraph::Step& s, const OnnxTensor& x) {
  absl::StatusOr<int> a = NormalisedAxis(s.axis, static_cast<int>(x.shape.size()));
  if (!a.ok()) return a.status();
  absl::StatusOr<Split> sp = SplitAt(x.shape, s.axis, false);
  if (!sp.ok()) return sp.status();
  if (sp->n == 0) return absl::InvalidArgumentError("the reduced axis is empty");
  OnnxTensor out;
  out.is_int = true;
  out.shape = x.shape;
  if (s.keepdims) {
    out.shape[static_cast<size_t>(*a)] = 1;
  } else {
    out.shape.erase(out.shape.begin() + *a);
  }
  for (int64_t o = 0; o < sp->outer; ++o) {
    for (int64_t in = 0; in < sp->inner; ++in) {
      auto at = [&](int64_t j) {
        return x.f[static_cast<size_t>((o * sp->n + j) * sp->inner + in)];
      };
      int64_t best = 0;
      for (int64_t j = 1; j < sp->n; ++j) {
        if (s.select_last ? at(j) >= at(best) : at(j) > at(best)) best = j;
      }
      out.i.push_back(best);
    }
  }
  return out;
}

}  // namespace

OnnxGraph::OnnxGraph() = default;
OnnxGraph::OnnxGraph(OnnxGraph&&) noexcept = default;
OnnxGraph& OnnxGraph::operator=(OnnxGraph&&) noexcept = default;
OnnxGraph::~OnnxGraph() = default;

absl::StatusOr<OnnxGraph> OnnxGraph::Compile(const onnx::ModelProto& model, int obs_dim,
                                             const std::string& output) {
  int64_t opset = -1;
  for (const onnx::OperatorSetIdProto& o : model.opset_import()) {
    if (o.domain().empty() || o.domain() == "ai.onnx") opset = o.version();
  }
  if (opset < 7 || opset > 21) {
    return absl::InvalidArgumentError(absl::StrCat(
        "opset_import: the ai.onnx opset is ",
        opset < 0 ? std::string("missing") : absl::StrCat(opset), "; opsets 7..21 are supported"));
  }
  if (!model.has_graph()) return absl::InvalidArgumentError("the model has no graph");
  const onnx::GraphProto& g = model.graph();
  if (g.node_size() > kMaxOnnxNodes) {
    return absl::InvalidArgumentError(
        absl::StrCat("graph: ", g.node_size(), " nodes exceed the limit ", kMaxOnnxNodes));
  }
  if (g.sparse_initializer_size() > 0) {
    return Invalid(
        absl::StrCat("sparse initializer '", g.sparse_initializer(0).values().name(), "'"),
        "sparse initializers are not supported");
  }

  OnnxGraph graph;
  std::map<std::string, int> value_of;
  auto define = [&](const std::string& name, const std::string& where) -> absl::StatusOr<int> {
    if (name.empty()) return Invalid(where, "defines a value with an empty name");
    if (!value_of.emplace(name, static_cast<int>(graph.is_constant_.size())).second) {
      return Invalid(where, absl::StrCat("value '", name, "' is defined more than once"));
    }
    graph.is_constant_.push_back(false);
    graph.constants_.emplace_back();
    return static_cast<int>(graph.is_constant_.size()) - 1;
  };

  for (const onnx::TensorProto& t : g.initializer()) {
    absl::StatusOr<OnnxTensor> tensor = ReadInitializer(t);
    if (!tensor.ok()) return tensor.status();
    absl::StatusOr<int> v = define(t.name(), absl::StrCat("initializer '", t.name(), "'"));
    if (!v.ok()) return v.status();
    graph.is_constant_[static_cast<size_t>(*v)] = true;
    graph.constants_[static_cast<size_t>(*v)] = *std::move(tensor);
  }

  // The one graph input that is not an initializer (older writers list initializers as inputs).
  const onnx::ValueInfoProto* input = nullptr;
  for (const onnx::ValueInfoProto& in : g.input()) {
    if (value_of.count(in.name()) > 0) continue;
    if (input != nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("graph inputs '", input->name(), "' and '",
                                                     in.name(),
                                                     "': a policy takes exactly one input, the "
                                                     "observation"));
    }
    input = &in;
  }
  if (input == nullptr) return absl::InvalidArgumentError("graph: has no input (the observation)");
  const std::string in_where = absl::StrCat("input '", input->name(), "'");
  if (!input->type().has_tensor_type() ||
      input->type().tensor_type().elem_type() != onnx::TensorProto::FLOAT) {
    const std::string type =
        input->type().has_tensor_type()
            ? onnx::TensorProto_DataType_Name(input->type().tensor_type().elem_type())
            : std::string("not a tensor");
    return Invalid(in_where,
                   absl::StrCat("has element type ", type, "; observations are float32 (FLOAT)"));
  }
  graph.input_shape_ = {1, obs_dim};
  if (input->type().tensor_type().has_shape()) {
    const onnx::TensorShapeProto& shape = input->type().tensor_type().shape();
    if (shape.dim_size() != 1 && shape.dim_size() != 2) {
      return Invalid(in_where, absl::StrCat("has rank ", shape.dim_size(), "; must be [N, ",
                                            obs_dim, "] or [", obs_dim, "]"));
    }
    if (shape.dim_size() == 1) graph.input_shape_ = {obs_dim};
    const onnx::TensorShapeProto::Dimension& width = shape.dim(shape.dim_size() - 1);
    if (width.has_dim_value() && width.dim_value() != obs_dim) {
      return Invalid(in_where, absl::StrCat("has width ", width.dim_value(),
                                            "; the environment's observations have ", obs_dim,
                                            " components (must be equal)"));
    }
    if (shape.dim_size() == 2 && shape.dim(0).has_dim_value() && shape.dim(0).dim_value() != 1) {
      return Invalid(in_where, absl::StrCat("has a fixed batch size ", shape.dim(0).dim_value(),
                                            "; it must be symbolic or 1"));
    }
  }
  absl::StatusOr<int> in_value = define(input->name(), in_where);
  if (!in_value.ok()) return in_value.status();
  graph.input_ = *in_value;

  // Nodes: op, attributes and the value each defines; then a topological order (Kahn).
  std::vector<Step> steps(static_cast<size_t>(g.node_size()));
  std::vector<const OpInfo*> infos(steps.size());
  for (int k = 0; k < g.node_size(); ++k) {
    const onnx::NodeProto& node = g.node(k);
    Step& s = steps[static_cast<size_t>(k)];
    s.label = absl::StrCat(
        "node ", node.name().empty() ? absl::StrCat("#", k) : absl::StrCat("'", node.name(), "'"),
        " (op ", node.op_type(), ")");
    if (!node.domain().empty() && node.domain() != "ai.onnx") {
      return Invalid(s.label, absl::StrCat("domain '", node.domain(),
                                           "' is not supported; only ai.onnx ops are"));
    }
    const auto it = std::find_if(Ops().begin(), Ops().end(),
                                 [&](const OpInfo& o) { return node.op_type() == o.name; });
    if (it == Ops().end()) {
      return Invalid(s.label, absl::StrCat("op '", node.op_type(),
                                           "' is not supported; supported ops: ", SupportedOps()));
    }
    infos[static_cast<size_t>(k)] = &*it;
    s.op = it->op;
    s.legacy_softmax = opset < 13;
    s.legacy_clip = opset < 11;
    if (s.op == Op::kSoftmax || s.op == Op::kLogSoftmax) s.axis = opset < 13 ? 1 : -1;
    if (absl::Status st = ReadAttributes(node, *it, &s); !st.ok()) return st;
    const int max_in = s.op == Op::kClip && s.legacy_clip ? 1 : it->max_inputs;
    if (node.input_size() < it->min_inputs || (max_in >= 0 && node.input_size() > max_in)) {
      return Invalid(
          s.label, absl::StrCat("has ", node.input_size(), " inputs; the op takes ", it->min_inputs,
                                max_in < 0 ? " or more" : absl::StrCat("..", max_in)));
    }
    if (node.output_size() != 1) {
      return Invalid(
          s.label, absl::StrCat("has ", node.output_size(), " outputs; exactly one is supported"));
    }
    absl::StatusOr<int> out = define(node.output(0), s.label);
    if (!out.ok()) return out.status();
    s.out = *out;
  }
  std::vector<int> producer(graph.is_constant_.size(), -1);
  for (size_t k = 0; k < steps.size(); ++k)
    producer[static_cast<size_t>(steps[k].out)] = static_cast<int>(k);
  std::vector<int> pending(steps.size(), 0);
  std::vector<std::vector<int>> users(steps.size());
  for (int k = 0; k < g.node_size(); ++k) {
    Step& s = steps[static_cast<size_t>(k)];
    for (int j = 0; j < g.node(k).input_size(); ++j) {
      const std::string& name = g.node(k).input(j);
      if (name.empty()) {
        const bool optional = (s.op == Op::kGemm && j == 2) || (s.op == Op::kClip && j > 0);
        if (!optional) return Invalid(s.label, absl::StrCat("input ", j, " is missing"));
        s.in.push_back(-1);
        continue;
      }
      const auto v = value_of.find(name);
      if (v == value_of.end()) {
        return Invalid(s.label, absl::StrCat("input '", name,
                                             "' is neither a graph input, an initializer nor "
                                             "another node's output"));
      }
      s.in.push_back(v->second);
      const int p = producer[static_cast<size_t>(v->second)];
      if (p >= 0) {
        ++pending[static_cast<size_t>(k)];
        users[static_cast<size_t>(p)].push_back(k);
      }
    }
    if (s.op == Op::kReshape) {
      const int shape = s.in[1];
      if (!graph.is_constant_[static_cast<size_t>(shape)] ||
          !graph.constants_[static_cast<size_t>(shape)].is_int ||
          graph.constants_[static_cast<size_t>(shape)].shape.size() != 1) {
        return Invalid(s.label, "the shape (input 1) must be a 1-D INT64 initializer");
      }
    }
  }
  std::deque<int> ready;
  for (size_t k = 0; k < steps.size(); ++k) {
    if (pending[k] == 0) ready.push_back(static_cast<int>(k));
  }
  std::vector<int> order;
  while (!ready.empty()) {
    const int k = ready.front();
    ready.pop_front();
    order.push_back(k);
    for (int u : users[static_cast<size_t>(k)]) {
      if (--pending[static_cast<size_t>(u)] == 0) ready.push_back(u);
    }
  }
  if (order.size() != steps.size()) {
    for (size_t k = 0; k < steps.size(); ++k) {
      if (pending[k] > 0)
        return Invalid(steps[k].label, "is on a cycle (its inputs depend on its output)");
    }
  }
  for (int k : order) graph.steps_.push_back(std::move(steps[static_cast<size_t>(k)]));

  // The output.
  if (g.output_size() == 0) return absl::InvalidArgumentError("graph: has no output");
  std::vector<std::string> names;
  for (const onnx::ValueInfoProto& o : g.output()) names.push_back(o.name());
  graph.output_ = output.empty() ? names[0] : output;
  if (std::find(names.begin(), names.end(), graph.output_) == names.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("output '", graph.output_,
                     "' is not a graph output; the graph's outputs: ", absl::StrJoin(names, ", ")));
  }
  const auto out = value_of.find(graph.output_);
  if (out == value_of.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("output '", graph.output_, "' is not computed by any node"));
  }
  graph.output_value_ = out->second;
  const int p = producer[static_cast<size_t>(out->second)];
  if (p >= 0) graph.output_producer_ = infos[static_cast<size_t>(p)]->name;

  // Every shape is fixed by the input's: one evaluation checks them all.
  const std::vector<float> zeros(static_cast<size_t>(obs_dim), 0.0f);
  absl::StatusOr<OnnxTensor> check = graph.Run(zeros);
  if (!check.ok()) return check.status();
  return graph;
}

absl::StatusOr<OnnxTensor> OnnxGraph::Run(std::span<const float> obs) const {
  std::vector<OnnxTensor> live(is_constant_.size());
  auto get = [&](int v) -> const OnnxTensor& {
    return is_constant_[static_cast<size_t>(v)] ? constants_[static_cast<size_t>(v)]
                                                : live[static_cast<size_t>(v)];
  };
  OnnxTensor& x = live[static_cast<size_t>(input_)];
  x.shape = input_shape_;
  x.f.assign(obs.begin(), obs.end());

  for (const Step& s : steps_) {
    std::vector<const OnnxTensor*> in;
    for (int v : s.in) in.push_back(v < 0 ? nullptr : &get(v));
    // Only Reshape, Flatten, Identity and ArgMax's output handle int64 values.
    const bool int_ok = s.op == Op::kReshape || s.op == Op::kFlatten || s.op == Op::kIdentity;
    for (size_t j = 0; j < in.size(); ++j) {
      const bool shape_input = s.op == Op::kReshape && j == 1;
      if (in[j] != nullptr && in[j]->is_int && !int_ok && !shape_input) {
        return Invalid(s.label, absl::StrCat("input ", j, " is INT64; the op takes FLOAT"));
      }
    }
    absl::StatusOr<OnnxTensor> y;
    switch (s.op) {
      case Op::kGemm:
        y = Gemm(s, *in[0], *in[1], in.size() > 2 ? in[2] : nullptr);
        break;
      case Op::kMatMul:
        y = MatMul(*in[0], *in[1]);
        break;
      case Op::kAdd:
      case Op::kSub:
      case Op::kMul:
      case Op::kDiv:
        y = Binary(s.op, *in[0], *in[1]);
        break;
      case Op::kTanh:
      case Op::kRelu:
      case Op::kSigmoid: {
        OnnxTensor t = *in[0];
        for (float& v : t.f) {
          v = s.op == Op::kTanh ? std::tanh(v) : s.op == Op::kRelu ? std::max(v, 0.0f) : Sigmoid(v);
        }
        y = std::move(t);
        break;
      }
      case Op::kSoftmax:
      case Op::kLogSoftmax: {
        absl::StatusOr<Split> sp = SplitAt(in[0]->shape, s.axis, s.legacy_softmax);
        if (!sp.ok()) {
          y = sp.status();
          break;
        }
        OnnxTensor t = *in[0];
        if (sp->n > 0) Softmax(*sp, s.op == Op::kLogSoftmax, &t.f);
        y = std::move(t);
        break;
      }
      case Op::kArgMax:
        y = ArgMax(s, *in[0]);
        break;
      case Op::kFlatten: {
        const int64_t rank = static_cast<int64_t>(in[0]->shape.size());
        if (s.axis < -rank || s.axis > rank) {
          y = absl::InvalidArgumentError(absl::StrCat("axis = ", s.axis,
                                                      " is out of range for rank ", rank,
                                                      ": must be in ", -rank, "..", rank));
          break;
        }
        OnnxTensor t = *in[0];
        const size_t k = static_cast<size_t>(s.axis < 0 ? s.axis + rank : s.axis);
        t.shape = {Product(in[0]->shape, 0, k), Product(in[0]->shape, k, in[0]->shape.size())};
        y = std::move(t);
        break;
      }
      case Op::kReshape:
        y = Reshape(s, *in[0], *in[1]);
        break;
      case Op::kIdentity:
        y = *in[0];
        break;
      case Op::kClip: {
        float lo = s.clip_min, hi = s.clip_max;
        bool ok = true;
        for (size_t j = 1; j < in.size(); ++j) {
          if (in[j] == nullptr) continue;
          if (in[j]->size() != 1) {
            y = absl::InvalidArgumentError(
                absl::StrCat("input ", j, " (the bound) must hold one value"));
            ok = false;
            break;
          }
          (j == 1 ? lo : hi) = in[j]->f[0];
        }
        if (!ok) break;
        OnnxTensor t = *in[0];
        for (float& v : t.f) v = std::min(std::max(v, lo), hi);
        y = std::move(t);
        break;
      }
      case Op::kConcat:
        y = Concat(s.axis, in);
        break;
    }
    if (!y.ok()) return Invalid(s.label, std::string(y.status().message()));
    live[static_cast<size_t>(s.out)] = *std::move(y);
  }
  return get(output_value_);
}

}  // namespace xrl::exports
