#include "core/export/onnx_ops.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace xrl::exports {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Per-dimension strides (or indices) of a tensor of rank <= kMaxOnnxRank, on the stack.
using Dims = std::array<int64_t, kMaxOnnxRank>;

const std::vector<OnnxOpInfo>& Ops() {
  static const std::vector<OnnxOpInfo> ops = {
      {"Abs", OnnxOp::kAbs, 1, 1},
      {"Add", OnnxOp::kAdd, 2, 2},
      {"ArgMax", OnnxOp::kArgMax, 1, 1},
      {"Cast", OnnxOp::kCast, 1, 1},
      {"Clip", OnnxOp::kClip, 1, 3},
      {"Concat", OnnxOp::kConcat, 1, -1},
      {"Constant", OnnxOp::kConstant, 0, 0},
      {"ConstantOfShape", OnnxOp::kConstantOfShape, 1, 1},
      {"Div", OnnxOp::kDiv, 2, 2},
      {"Elu", OnnxOp::kElu, 1, 1},
      {"Exp", OnnxOp::kExp, 1, 1},
      {"Expand", OnnxOp::kExpand, 2, 2},
      {"Flatten", OnnxOp::kFlatten, 1, 1},
      {"Gather", OnnxOp::kGather, 2, 2},
      {"GatherElements", OnnxOp::kGatherElements, 2, 2},
      {"Gemm", OnnxOp::kGemm, 2, 3},
      {"Identity", OnnxOp::kIdentity, 1, 1},
      {"LeakyRelu", OnnxOp::kLeakyRelu, 1, 1},
      {"Log", OnnxOp::kLog, 1, 1},
      {"LogSoftmax", OnnxOp::kLogSoftmax, 1, 1},
      {"MatMul", OnnxOp::kMatMul, 2, 2},
      {"Mul", OnnxOp::kMul, 2, 2},
      {"Neg", OnnxOp::kNeg, 1, 1},
      {"Pow", OnnxOp::kPow, 2, 2},
      {"ReduceLogSumExp", OnnxOp::kReduceLogSumExp, 1, 2},
      {"ReduceMax", OnnxOp::kReduceMax, 1, 2},
      {"ReduceMean", OnnxOp::kReduceMean, 1, 2},
      {"ReduceSum", OnnxOp::kReduceSum, 1, 2},
      {"Relu", OnnxOp::kRelu, 1, 1},
      {"Reshape", OnnxOp::kReshape, 2, 2},
      {"Shape", OnnxOp::kShape, 1, 1},
      {"Sigmoid", OnnxOp::kSigmoid, 1, 1},
      {"Slice", OnnxOp::kSlice, 1, 5},
      {"Softmax", OnnxOp::kSoftmax, 1, 1},
      {"Sqrt", OnnxOp::kSqrt, 1, 1},
      {"Squeeze", OnnxOp::kSqueeze, 1, 2},
      {"Sub", OnnxOp::kSub, 2, 2},
      {"Tanh", OnnxOp::kTanh, 1, 1},
      {"Unsqueeze", OnnxOp::kUnsqueeze, 1, 2},
  };
  return ops;
}

// The attributes each op may carry (all others are refused).
std::vector<std::string> AttributesOf(OnnxOp op) {
  switch (op) {
    case OnnxOp::kArgMax:
      return {"axis", "keepdims", "select_last_index"};
    case OnnxOp::kCast:
      return {"to", "saturate"};
    case OnnxOp::kClip:
      return {"min", "max"};
    case OnnxOp::kConcat:
    case OnnxOp::kFlatten:
    case OnnxOp::kGather:
    case OnnxOp::kGatherElements:
    case OnnxOp::kSoftmax:
    case OnnxOp::kLogSoftmax:
      return {"axis"};
    case OnnxOp::kConstant:
      return {"value", "value_float", "value_floats", "value_int", "value_ints"};
    case OnnxOp::kConstantOfShape:
      return {"value"};
    case OnnxOp::kElu:
    case OnnxOp::kLeakyRelu:
      return {"alpha"};
    case OnnxOp::kGemm:
      return {"alpha", "beta", "transA", "transB"};
    case OnnxOp::kReduceLogSumExp:
    case OnnxOp::kReduceMax:
    case OnnxOp::kReduceMean:
    case OnnxOp::kReduceSum:
      return {"axes", "keepdims", "noop_with_empty_axes"};
    case OnnxOp::kReshape:
      return {"allowzero"};
    case OnnxOp::kShape:
      return {"start", "end"};
    case OnnxOp::kSlice:
      return {"starts", "ends", "axes"};
    case OnnxOp::kSqueeze:
    case OnnxOp::kUnsqueeze:
      return {"axes"};
    default:
      return {};
  }
}

onnx::AttributeProto::AttributeType TypeOfAttribute(const std::string& name) {
  static const std::map<std::string, onnx::AttributeProto::AttributeType> types = {
      {"alpha", onnx::AttributeProto::FLOAT},       {"beta", onnx::AttributeProto::FLOAT},
      {"min", onnx::AttributeProto::FLOAT},         {"max", onnx::AttributeProto::FLOAT},
      {"value_float", onnx::AttributeProto::FLOAT}, {"value_floats", onnx::AttributeProto::FLOATS},
      {"value_ints", onnx::AttributeProto::INTS},   {"axes", onnx::AttributeProto::INTS},
      {"starts", onnx::AttributeProto::INTS},       {"ends", onnx::AttributeProto::INTS},
      {"value", onnx::AttributeProto::TENSOR},
  };
  const auto it = types.find(name);
  return it == types.end() ? onnx::AttributeProto::INT : it->second;
}

const char* TypeName(onnx::AttributeProto::AttributeType t) {
  switch (t) {
    case onnx::AttributeProto::FLOAT:
      return "a float";
    case onnx::AttributeProto::FLOATS:
      return "a list of floats";
    case onnx::AttributeProto::INTS:
      return "a list of ints";
    case onnx::AttributeProto::TENSOR:
      return "a tensor";
    default:
      return "an int";
  }
}

absl::Status Invalid(const std::string& problem) { return absl::InvalidArgumentError(problem); }

// `axis` in [-rank, rank - 1] as a non-negative index.
absl::StatusOr<int> NormalisedAxis(int64_t axis, int rank) {
  const int64_t hi = rank;
  if (axis < -hi || axis >= hi) {
    return Invalid(absl::StrCat("axis = ", axis, " is out of range for rank ", rank,
                                ": must be in ", -hi, "..", hi - 1));
  }
  return static_cast<int>(axis < 0 ? axis + hi : axis);
}

int64_t Product(const std::vector<int64_t>& shape, size_t begin, size_t end) {
  int64_t n = 1;
  for (size_t k = begin; k < end; ++k) n *= shape[k];
  return n;
}

// Sizes out's values for out->shape (already set) and type `is_int`, keeping their storage.
absl::Status Prepare(bool is_int, OnnxTensor* out) {
  absl::StatusOr<int64_t> n = OnnxCheckedSize(out->shape);
  if (!n.ok()) return n.status();
  out->is_int = is_int;
  if (is_int) {
    out->i.resize(static_cast<size_t>(*n));
    out->f.clear();
  } else {
    out->f.resize(static_cast<size_t>(*n));
    out->i.clear();
  }
  return absl::OkStatus();
}

// Copies x's values (any type) into *out, whose shape the caller sets.
void CopyValues(const OnnxTensor& x, OnnxTensor* out) {
  out->is_int = x.is_int;
  if (x.is_int) {
    out->i.assign(x.i.begin(), x.i.end());
    out->f.clear();
  } else {
    out->f.assign(x.f.begin(), x.f.end());
    out->i.clear();
  }
}

absl::Status RequireFloat(const OnnxTensor& x, int input) {
  if (x.is_int) return Invalid(absl::StrCat("input ", input, " is INT64; the op takes FLOAT"));
  return absl::OkStatus();
}

absl::Status RequireInt(const OnnxTensor* x, int input, const char* what) {
  if (x == nullptr || !x->is_int || x->shape.size() > 1) {
    return Invalid(absl::StrCat("input ", input, " (", what, ") must be a 1-D INT64 tensor"));
  }
  return absl::OkStatus();
}

// Numpy broadcasting of `a` and `b` into *out.
absl::Status BroadcastShape(const std::vector<int64_t>& a, const std::vector<int64_t>& b,
                            std::vector<int64_t>* out) {
  const size_t rank = std::max(a.size(), b.size());
  if (rank > static_cast<size_t>(kMaxOnnxRank)) {
    return Invalid(absl::StrCat("rank ", rank, " exceeds the limit ", kMaxOnnxRank));
  }
  out->resize(rank);
  for (size_t k = 0; k < rank; ++k) {
    const int64_t da = k < rank - a.size() ? 1 : a[k - (rank - a.size())];
    const int64_t db = k < rank - b.size() ? 1 : b[k - (rank - b.size())];
    if (da != db && da != 1 && db != 1) {
      return Invalid(absl::StrCat("shapes ", OnnxShapeText(a), " and ", OnnxShapeText(b),
                                  " do not broadcast"));
    }
    (*out)[k] = da == 1 ? db : da;
  }
  return absl::OkStatus();
}

// Whether `from` broadcasts to `to` without changing it (unidirectional broadcasting).
bool BroadcastsTo(const std::vector<int64_t>& from, const std::vector<int64_t>& to) {
  if (from.size() > to.size()) return false;
  for (size_t k = 0; k < from.size(); ++k) {
    const int64_t d = from[from.size() - 1 - k];
    if (d != 1 && d != to[to.size() - 1 - k]) return false;
  }
  return true;
}

// Strides of `shape` seen as broadcast to `out` (0 along broadcast dimensions). Precondition:
// shape.size() <= out.size() <= kMaxOnnxRank.
Dims BroadcastStrides(const std::vector<int64_t>& shape, const std::vector<int64_t>& out) {
  assert(shape.size() <= out.size() && out.size() <= static_cast<size_t>(kMaxOnnxRank));
  Dims strides{};
  int64_t stride = 1;
  for (size_t k = shape.size(); k-- > 0;) {
    const size_t o = k + (out.size() - shape.size());
    strides[o] = shape[k] == 1 ? 0 : stride;
    stride *= shape[k];
  }
  return strides;
}

// Row-major strides of `shape`.
Dims Strides(const std::vector<int64_t>& shape) {
  Dims strides{};
  int64_t stride = 1;
  for (size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  return strides;
}

// Calls f(k, ia, ib) for every element k of `shape` in row-major order, with the offsets of two
// inputs whose strides along each dimension are sa and sb.
template <typename F>
void ForEachStrided(const std::vector<int64_t>& shape, const Dims& sa, const Dims& sb, int64_t n,
                    F f) {
  Dims index{};
  int64_t ia = 0, ib = 0;
  for (int64_t k = 0; k < n; ++k) {
    f(k, ia, ib);
    // Odometer increment of the index, moving both offsets along.
    for (size_t d = shape.size(); d-- > 0;) {
      ++index[d];
      ia += sa[d];
      ib += sb[d];
      if (index[d] < shape[d]) break;
      ia -= sa[d] * index[d];
      ib -= sb[d] * index[d];
      index[d] = 0;
    }
  }
}

// Whether `b` holds one value per element of `out`'s last axis and is 1 along every other axis
// (a bias or per-feature statistic), so that it repeats row by row.
bool IsRowBroadcast(const std::vector<int64_t>& b, const std::vector<int64_t>& out) {
  if (b.empty() || out.empty() || b.size() > out.size() || b.back() != out.back()) return false;
  for (size_t k = 0; k + 1 < b.size(); ++k) {
    if (b[k] != 1) return false;
  }
  return true;
}

template <typename A, typename B, typename R, typename F>
void BroadcastLoop(const std::vector<A>& a, const std::vector<int64_t>& a_shape,
                   const std::vector<B>& b, const std::vector<int64_t>& b_shape,
                   const std::vector<int64_t>& out_shape, std::vector<R>* out, F f) {
  if (a_shape == b_shape) {
    for (size_t k = 0; k < out->size(); ++k) (*out)[k] = f(a[k], b[k]);
    return;
  }
  if (b.size() == 1) {
    const B y = b[0];
    for (size_t k = 0; k < out->size(); ++k) (*out)[k] = f(a[k], y);
    return;
  }
  if (a_shape == out_shape && IsRowBroadcast(b_shape, out_shape)) {
    const size_t n = b.size();
    for (size_t k = 0; k < out->size(); ++k) (*out)[k] = f(a[k], b[k % n]);
    return;
  }
  ForEachStrided(
      out_shape, BroadcastStrides(a_shape, out_shape), BroadcastStrides(b_shape, out_shape),
      static_cast<int64_t>(out->size()), [&](int64_t k, int64_t ia, int64_t ib) {
        (*out)[static_cast<size_t>(k)] = f(a[static_cast<size_t>(ia)], b[static_cast<size_t>(ib)]);
      });
}

// Two's-complement int64 arithmetic without signed-overflow UB (shape computations only).
int64_t Wrap(uint64_t v) { return static_cast<int64_t>(v); }

absl::Status Binary(const OnnxNodeParams& p, const OnnxTensor& a, const OnnxTensor& b,
                    OnnxTensor* out) {
  const bool int_exponent = p.op == OnnxOp::kPow && !a.is_int && b.is_int;
  if (a.is_int != b.is_int && !int_exponent) {
    return Invalid("inputs 0 and 1 have different element types (FLOAT and INT64)");
  }
  if (absl::Status s = BroadcastShape(a.shape, b.shape, &out->shape); !s.ok()) return s;
  if (absl::Status s = Prepare(a.is_int, out); !s.ok()) return s;
  if (!a.is_int) {
    switch (p.op) {
      case OnnxOp::kAdd:
        BroadcastLoop(a.f, a.shape, b.f, b.shape, out->shape, &out->f,
                      [](float x, float y) { return x + y; });
        break;
      case OnnxOp::kSub:
        BroadcastLoop(a.f, a.shape, b.f, b.shape, out->shape, &out->f,
                      [](float x, float y) { return x - y; });
        break;
      case OnnxOp::kMul:
        BroadcastLoop(a.f, a.shape, b.f, b.shape, out->shape, &out->f,
                      [](float x, float y) { return x * y; });
        break;
      case OnnxOp::kDiv:
        BroadcastLoop(a.f, a.shape, b.f, b.shape, out->shape, &out->f,
                      [](float x, float y) { return x / y; });
        break;
      default:
        if (int_exponent) {
          BroadcastLoop(a.f, a.shape, b.i, b.shape, out->shape, &out->f,
                        [](float x, int64_t y) { return std::pow(x, static_cast<float>(y)); });
        } else {
          BroadcastLoop(a.f, a.shape, b.f, b.shape, out->shape, &out->f,
                        [](float x, float y) { return std::pow(x, y); });
        }
        break;
    }
    return absl::OkStatus();
  }
  if (p.op == OnnxOp::kPow) return Invalid("INT64 Pow is not supported");
  if (p.op == OnnxOp::kDiv) {
    for (int64_t v : b.i) {
      if (v == 0) return Invalid("INT64 division by zero");
    }
  }
  switch (p.op) {
    case OnnxOp::kAdd:
      BroadcastLoop(a.i, a.shape, b.i, b.shape, out->shape, &out->i, [](int64_t x, int64_t y) {
        return Wrap(static_cast<uint64_t>(x) + static_cast<uint64_t>(y));
      });
      break;
    case OnnxOp::kSub:
      BroadcastLoop(a.i, a.shape, b.i, b.shape, out->shape, &out->i, [](int64_t x, int64_t y) {
        return Wrap(static_cast<uint64_t>(x) - static_cast<uint64_t>(y));
      });
      break;
    case OnnxOp::kMul:
      BroadcastLoop(a.i, a.shape, b.i, b.shape, out->shape, &out->i, [](int64_t x, int64_t y) {
        return Wrap(static_cast<uint64_t>(x) * static_cast<uint64_t>(y));
      });
      break;
    default:
      // Floor division would differ from ONNX's truncation only for negative operands; ONNX
      // integer Div truncates, as C++ does.
      BroadcastLoop(a.i, a.shape, b.i, b.shape, out->shape, &out->i, [](int64_t x, int64_t y) {
        return y == -1 ? Wrap(0 - static_cast<uint64_t>(x)) : x / y;
      });
      break;
  }
  return absl::OkStatus();
}

// Eigen's vectorised tanh and exp (as nn::Mlp uses for xrl's own teachers): within a few float32
// ulp of the correctly rounded values, several times faster than libm's per element.
void Activate(OnnxActivation act, std::vector<float>* v) {
  Eigen::Map<Eigen::ArrayXf> x(v->data(), static_cast<Eigen::Index>(v->size()));
  switch (act) {
    case OnnxActivation::kNone:
      return;
    case OnnxActivation::kTanh:
      x = x.tanh();
      return;
    case OnnxActivation::kRelu:
      x = x.max(0.0f);
      return;
    case OnnxActivation::kSigmoid:
      x = (1.0f + (-x).exp()).inverse();
      return;
  }
}

absl::Status Unary(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  if (absl::Status s = RequireFloat(x, 0); !s.ok()) return s;
  out->shape = x.shape;
  CopyValues(x, out);
  std::vector<float>& v = out->f;
  switch (p.op) {
    case OnnxOp::kAbs:
      for (float& y : v) y = std::fabs(y);
      break;
    case OnnxOp::kNeg:
      for (float& y : v) y = -y;
      break;
    case OnnxOp::kSqrt:
      for (float& y : v) y = std::sqrt(y);
      break;
    case OnnxOp::kExp:
      for (float& y : v) y = std::exp(y);
      break;
    case OnnxOp::kLog:
      for (float& y : v) y = std::log(y);
      break;
    case OnnxOp::kTanh:
      Activate(OnnxActivation::kTanh, &v);
      break;
    case OnnxOp::kRelu:
      Activate(OnnxActivation::kRelu, &v);
      break;
    case OnnxOp::kSigmoid:
      Activate(OnnxActivation::kSigmoid, &v);
      break;
    case OnnxOp::kElu:
      for (float& y : v) y = y < 0.0f ? p.alpha * (std::exp(y) - 1.0f) : y;
      break;
    case OnnxOp::kLeakyRelu:
      for (float& y : v) y = y < 0.0f ? p.alpha * y : y;
      break;
    default:
      assert(false);
      break;
  }
  return absl::OkStatus();
}

// Adds `bias` (broadcasting unidirectionally to out's shape) to out's values.
absl::Status AddBias(const OnnxTensor& bias, const char* what, OnnxTensor* out) {
  if (bias.is_int || !BroadcastsTo(bias.shape, out->shape)) {
    return Invalid(absl::StrCat(what, " ", OnnxShapeText(bias.shape),
                                bias.is_int ? " is INT64" : " does not broadcast to ",
                                bias.is_int ? "" : OnnxShapeText(out->shape)));
  }
  if (bias.shape == out->shape) {
    for (size_t k = 0; k < out->f.size(); ++k) out->f[k] += bias.f[k];
    return absl::OkStatus();
  }
  if (IsRowBroadcast(bias.shape, out->shape)) {
    const size_t n = bias.f.size();
    for (size_t r = 0; r < out->f.size(); r += n) {
      for (size_t k = 0; k < n; ++k) out->f[r + k] += bias.f[k];
    }
    return absl::OkStatus();
  }
  const Dims sc = BroadcastStrides(bias.shape, out->shape);
  ForEachStrided(out->shape, sc, sc, static_cast<int64_t>(out->f.size()),
                 [&](int64_t k, int64_t ic, int64_t) {
                   out->f[static_cast<size_t>(k)] += bias.f[static_cast<size_t>(ic)];
                 });
  return absl::OkStatus();
}

absl::Status Gemm(const OnnxNodeParams& p, const OnnxTensor& a, const OnnxTensor& b,
                  const OnnxTensor* c, OnnxTensor* out) {
  if (a.is_int || b.is_int || a.shape.size() != 2 || b.shape.size() != 2) {
    return Invalid(absl::StrCat("A ", OnnxShapeText(a.shape), " and B ", OnnxShapeText(b.shape),
                                " must both be 2-D FLOAT"));
  }
  const int64_t m = p.trans_a ? a.shape[1] : a.shape[0];
  const int64_t k = p.trans_a ? a.shape[0] : a.shape[1];
  const int64_t kb = p.trans_b ? b.shape[1] : b.shape[0];
  const int64_t n = p.trans_b ? b.shape[0] : b.shape[1];
  if (k != kb) {
    return Invalid(absl::StrCat("A ", OnnxShapeText(a.shape), (p.trans_a ? " (transposed)" : ""),
                                " and B ", OnnxShapeText(b.shape),
                                (p.trans_b ? " (transposed)" : ""), " have inner dimensions ", k,
                                " and ", kb, " (must be equal)"));
  }
  out->shape = {m, n};
  if (absl::Status s = Prepare(false, out); !s.ok()) return s;
  const Eigen::Map<const RowMatrix> ma(a.f.data(), a.shape[0], a.shape[1]);
  const Eigen::Map<const RowMatrix> mb(b.f.data(), b.shape[0], b.shape[1]);
  Eigen::Map<RowMatrix> y(out->f.data(), m, n);
  if (p.trans_a && p.trans_b) {
    y.noalias() = ma.transpose() * mb.transpose();
  } else if (p.trans_a) {
    y.noalias() = ma.transpose() * mb;
  } else if (p.trans_b) {
    y.noalias() = ma * mb.transpose();
  } else {
    y.noalias() = ma * mb;
  }
  if (p.alpha != 1.0f) y *= p.alpha;
  if (c != nullptr) {
    if (p.beta == 1.0f) {
      if (absl::Status s = AddBias(*c, "C", out); !s.ok()) return s;
    } else {
      if (c->is_int || !BroadcastsTo(c->shape, out->shape)) {
        return Invalid(absl::StrCat("C ", OnnxShapeText(c->shape), " does not broadcast to ",
                                    OnnxShapeText(out->shape)));
      }
      const Dims sc = BroadcastStrides(c->shape, out->shape);
      ForEachStrided(out->shape, sc, sc, m * n, [&](int64_t e, int64_t ic, int64_t) {
        out->f[static_cast<size_t>(e)] += p.beta * c->f[static_cast<size_t>(ic)];
      });
    }
  }
  Activate(p.activation, &out->f);
  return absl::OkStatus();
}

absl::Status MatMul(const OnnxNodeParams& p, const OnnxTensor& a, const OnnxTensor& b,
                    const OnnxTensor* bias, OnnxTensor* out) {
  if (a.is_int || b.is_int || a.shape.empty() || b.shape.empty() || a.shape.size() > 2 ||
      b.shape.size() > 2) {
    return Invalid(absl::StrCat("A ", OnnxShapeText(a.shape), " and B ", OnnxShapeText(b.shape),
                                " must be 1-D or 2-D FLOAT (batched MatMul is not supported)"));
  }
  const int64_t m = a.shape.size() == 2 ? a.shape[0] : 1;
  const int64_t k = a.shape.back();
  const int64_t kb = b.shape[0];
  const int64_t n = b.shape.size() == 2 ? b.shape[1] : 1;
  if (k != kb) {
    return Invalid(absl::StrCat("A ", OnnxShapeText(a.shape), " and B ", OnnxShapeText(b.shape),
                                " have inner dimensions ", k, " and ", kb, " (must be equal)"));
  }
  out->shape.clear();
  if (a.shape.size() == 2) out->shape.push_back(m);
  if (b.shape.size() == 2) out->shape.push_back(n);
  if (absl::Status s = Prepare(false, out); !s.ok()) return s;
  const Eigen::Map<const RowMatrix> ma(a.f.data(), m, k);
  const Eigen::Map<const RowMatrix> mb(b.f.data(), k, n);
  Eigen::Map<RowMatrix> y(out->f.data(), m, n);
  y.noalias() = ma * mb;
  if (bias != nullptr) {
    if (absl::Status s = AddBias(*bias, "the bias", out); !s.ok()) return s;
  }
  Activate(p.activation, &out->f);
  return absl::OkStatus();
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

absl::Status Softmax(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  if (absl::Status s = RequireFloat(x, 0); !s.ok()) return s;
  absl::StatusOr<Split> sp = SplitAt(x.shape, p.axis, p.opset < 13);
  if (!sp.ok()) return sp.status();
  out->shape = x.shape;
  CopyValues(x, out);
  const bool log = p.op == OnnxOp::kLogSoftmax;
  std::vector<float>& v = out->f;
  for (int64_t o = 0; o < sp->outer; ++o) {
    for (int64_t in = 0; in < sp->inner; ++in) {
      auto at = [&](int64_t j) -> float& {
        return v[static_cast<size_t>((o * sp->n + j) * sp->inner + in)];
      };
      if (sp->n == 0) continue;
      float mx = at(0);
      for (int64_t j = 1; j < sp->n; ++j) mx = std::max(mx, at(j));
      float sum = 0.0f;
      for (int64_t j = 0; j < sp->n; ++j) sum += std::exp(at(j) - mx);
      const float log_sum = std::log(sum);
      for (int64_t j = 0; j < sp->n; ++j) {
        at(j) = log ? at(j) - mx - log_sum : std::exp(at(j) - mx) / sum;
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ArgMax(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  if (absl::Status s = RequireFloat(x, 0); !s.ok()) return s;
  absl::StatusOr<int> a = NormalisedAxis(p.axis, static_cast<int>(x.shape.size()));
  if (!a.ok()) return a.status();
  absl::StatusOr<Split> sp = SplitAt(x.shape, p.axis, false);
  if (!sp.ok()) return sp.status();
  if (sp->n == 0) return Invalid("the reduced axis is empty");
  out->shape = x.shape;
  if (p.keepdims) {
    out->shape[static_cast<size_t>(*a)] = 1;
  } else {
    out->shape.erase(out->shape.begin() + *a);
  }
  if (absl::Status s = Prepare(true, out); !s.ok()) return s;
  size_t e = 0;
  for (int64_t o = 0; o < sp->outer; ++o) {
    for (int64_t in = 0; in < sp->inner; ++in) {
      auto at = [&](int64_t j) {
        return x.f[static_cast<size_t>((o * sp->n + j) * sp->inner + in)];
      };
      int64_t best = 0;
      for (int64_t j = 1; j < sp->n; ++j) {
        if (p.select_last ? at(j) >= at(best) : at(j) > at(best)) best = j;
      }
      out->i[e++] = best;
    }
  }
  return absl::OkStatus();
}

absl::Status Flatten(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  const int64_t rank = static_cast<int64_t>(x.shape.size());
  if (p.axis < -rank || p.axis > rank) {
    return Invalid(absl::StrCat("axis = ", p.axis, " is out of range for rank ", rank,
                                ": must be in ", -rank, "..", rank));
  }
  const size_t k = static_cast<size_t>(p.axis < 0 ? p.axis + rank : p.axis);
  out->shape = {Product(x.shape, 0, k), Product(x.shape, k, x.shape.size())};
  CopyValues(x, out);
  return absl::OkStatus();
}

absl::Status Reshape(const OnnxNodeParams& p, const OnnxTensor& x, const OnnxTensor* shape,
                     OnnxTensor* out) {
  if (absl::Status s = RequireInt(shape, 1, "the shape"); !s.ok()) return s;
  if (shape->i.size() > static_cast<size_t>(kMaxOnnxRank)) {
    return Invalid(absl::StrCat("the shape has rank ", shape->i.size(), "; at most ", kMaxOnnxRank,
                                " is supported"));
  }
  out->shape.clear();
  int infer = -1;
  for (size_t k = 0; k < shape->i.size(); ++k) {
    const int64_t d = shape->i[k];
    if (d == -1) {
      if (infer >= 0) return Invalid("the shape has more than one -1");
      infer = static_cast<int>(k);
      out->shape.push_back(1);
    } else if (d == 0 && !p.allowzero) {
      if (k >= x.shape.size()) {
        return Invalid(absl::StrCat("shape entry ", k, " is 0 but the input ",
                                    OnnxShapeText(x.shape), " has no such axis"));
      }
      out->shape.push_back(x.shape[k]);
    } else if (d < 0) {
      return Invalid(absl::StrCat("shape entry ", k, " = ", d, " is invalid"));
    } else {
      out->shape.push_back(d);
    }
  }
  absl::StatusOr<int64_t> known = OnnxCheckedSize(out->shape);
  if (!known.ok()) return known.status();
  if (infer >= 0) {
    if (*known == 0 || x.size() % *known != 0) {
      return Invalid(
          absl::StrCat("cannot reshape ", OnnxShapeText(x.shape), " to ", OnnxShapeText(shape->i)));
    }
    out->shape[static_cast<size_t>(infer)] = x.size() / *known;
  } else if (*known != x.size()) {
    return Invalid(
        absl::StrCat("cannot reshape ", OnnxShapeText(x.shape), " to ", OnnxShapeText(shape->i)));
  }
  CopyValues(x, out);
  return absl::OkStatus();
}

absl::Status Clip(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in, OnnxTensor* out) {
  if (absl::Status s = RequireFloat(*in[0], 0); !s.ok()) return s;
  float lo = p.clip_min, hi = p.clip_max;
  for (size_t j = 1; j < in.size(); ++j) {
    if (in[j] == nullptr) continue;
    if (in[j]->size() != 1 || in[j]->is_int) {
      return Invalid(absl::StrCat("input ", j, " (the bound) must hold one FLOAT value"));
    }
    (j == 1 ? lo : hi) = in[j]->f[0];
  }
  out->shape = in[0]->shape;
  CopyValues(*in[0], out);
  for (float& v : out->f) v = std::min(std::max(v, lo), hi);
  return absl::OkStatus();
}

absl::Status Concat(const OnnxNodeParams& p, std::span<const OnnxTensor* const> xs,
                    OnnxTensor* out) {
  const OnnxTensor& first = *xs[0];
  absl::StatusOr<int> a = NormalisedAxis(p.axis, static_cast<int>(first.shape.size()));
  if (!a.ok()) return a.status();
  const size_t ax = static_cast<size_t>(*a);
  out->shape = first.shape;
  out->shape[ax] = 0;
  for (const OnnxTensor* x : xs) {
    bool same = x != nullptr && x->shape.size() == first.shape.size() && x->is_int == first.is_int;
    for (size_t k = 0; same && k < first.shape.size(); ++k) {
      same = k == ax || x->shape[k] == first.shape[k];
    }
    if (!same) {
      return Invalid(absl::StrCat("inputs ", OnnxShapeText(first.shape), " and ",
                                  x == nullptr ? "(missing)" : OnnxShapeText(x->shape),
                                  " differ in type or outside axis ", ax));
    }
    out->shape[ax] += x->shape[ax];
  }
  if (absl::Status s = Prepare(first.is_int, out); !s.ok()) return s;
  const int64_t outer = Product(first.shape, 0, ax);
  size_t e = 0;
  for (int64_t o = 0; o < outer; ++o) {
    for (const OnnxTensor* x : xs) {
      const size_t block = static_cast<size_t>(Product(x->shape, ax, x->shape.size()));
      const size_t begin = static_cast<size_t>(o) * block;
      if (first.is_int) {
        std::copy_n(x->i.begin() + static_cast<std::ptrdiff_t>(begin), block,
                    out->i.begin() + static_cast<std::ptrdiff_t>(e));
      } else {
        std::copy_n(x->f.begin() + static_cast<std::ptrdiff_t>(begin), block,
                    out->f.begin() + static_cast<std::ptrdiff_t>(e));
      }
      e += block;
    }
  }
  return absl::OkStatus();
}

// float -> int64 truncating toward zero and saturating (NaN -> 0): ONNX leaves these cases
// undefined; C++'s conversion would be undefined behaviour.
int64_t SaturatingInt(float v, int64_t lo, int64_t hi) {
  if (!(v == v)) return 0;
  if (v <= static_cast<float>(lo)) return lo;
  if (v >= static_cast<float>(hi)) return hi;
  return static_cast<int64_t>(v);
}

absl::Status Cast(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  out->shape = x.shape;
  const bool to_float =
      p.cast_to == onnx::TensorProto::FLOAT || p.cast_to == onnx::TensorProto::DOUBLE;
  const bool to_int32 = p.cast_to == onnx::TensorProto::INT32;
  if (!to_float && !to_int32 && p.cast_to != onnx::TensorProto::INT64) {
    return Invalid(absl::StrCat("to = ", p.cast_to,
                                " is not supported; FLOAT (1), INT32 (6), INT64 (7) and DOUBLE "
                                "(11, computed in float32) are"));
  }
  if (to_float == !x.is_int) {
    CopyValues(x, out);
    if (to_int32) {
      for (int64_t& v : out->i) {
        v = std::clamp<int64_t>(v, std::numeric_limits<int32_t>::min(),
                                std::numeric_limits<int32_t>::max());
      }
    }
    return absl::OkStatus();
  }
  if (absl::Status s = Prepare(!to_float, out); !s.ok()) return s;
  if (to_float) {
    for (size_t k = 0; k < x.i.size(); ++k) out->f[k] = static_cast<float>(x.i[k]);
  } else {
    const int64_t lo = to_int32 ? std::numeric_limits<int32_t>::min() : -(int64_t{1} << 62);
    const int64_t hi = to_int32 ? std::numeric_limits<int32_t>::max() : int64_t{1} << 62;
    for (size_t k = 0; k < x.f.size(); ++k) out->i[k] = SaturatingInt(x.f[k], lo, hi);
  }
  return absl::OkStatus();
}

absl::Status Shape(const OnnxNodeParams& p, const OnnxTensor& x, OnnxTensor* out) {
  const int64_t rank = static_cast<int64_t>(x.shape.size());
  const int64_t start =
      std::clamp<int64_t>(p.shape_start < 0 ? p.shape_start + rank : p.shape_start, 0, rank);
  const int64_t end = std::clamp<int64_t>(
      p.shape_end < 0 ? p.shape_end + rank : std::min(p.shape_end, rank), 0, rank);
  out->shape = {std::max<int64_t>(end - start, 0)};
  if (absl::Status s = Prepare(true, out); !s.ok()) return s;
  for (int64_t k = start; k < end; ++k)
    out->i[static_cast<size_t>(k - start)] = x.shape[static_cast<size_t>(k)];
  return absl::OkStatus();
}

// Copies element `from` of x into element `to` of out (same type).
void CopyElement(const OnnxTensor& x, int64_t from, OnnxTensor* out, int64_t to) {
  if (x.is_int) {
    out->i[static_cast<size_t>(to)] = x.i[static_cast<size_t>(from)];
  } else {
    out->f[static_cast<size_t>(to)] = x.f[static_cast<size_t>(from)];
  }
}

absl::Status Gather(const OnnxNodeParams& p, const OnnxTensor& x, const OnnxTensor& idx,
                    OnnxTensor* out) {
  if (!idx.is_int) return Invalid("input 1 (the indices) must be INT64");
  absl::StatusOr<int> a = NormalisedAxis(p.axis, static_cast<int>(x.shape.size()));
  if (!a.ok()) return a.status();
  const size_t ax = static_cast<size_t>(*a);
  const int64_t dim = x.shape[ax];
  for (int64_t v : idx.i) {
    if (v < -dim || v >= dim) {
      return Invalid(absl::StrCat("index ", v, " is out of range for axis ", ax, " of size ", dim));
    }
  }
  out->shape.assign(x.shape.begin(), x.shape.begin() + static_cast<std::ptrdiff_t>(ax));
  out->shape.insert(out->shape.end(), idx.shape.begin(), idx.shape.end());
  out->shape.insert(out->shape.end(), x.shape.begin() + static_cast<std::ptrdiff_t>(ax) + 1,
                    x.shape.end());
  if (absl::Status s = Prepare(x.is_int, out); !s.ok()) return s;
  const int64_t outer = Product(x.shape, 0, ax);
  const int64_t inner = Product(x.shape, ax + 1, x.shape.size());
  int64_t e = 0;
  for (int64_t o = 0; o < outer; ++o) {
    for (int64_t v : idx.i) {
      const int64_t j = v < 0 ? v + dim : v;
      for (int64_t in = 0; in < inner; ++in) CopyElement(x, (o * dim + j) * inner + in, out, e++);
    }
  }
  return absl::OkStatus();
}

absl::Status GatherElements(const OnnxNodeParams& p, const OnnxTensor& x, const OnnxTensor& idx,
                            OnnxTensor* out) {
  if (!idx.is_int) return Invalid("input 1 (the indices) must be INT64");
  if (idx.shape.size() != x.shape.size() || x.shape.empty()) {
    return Invalid(absl::StrCat("data ", OnnxShapeText(x.shape), " and indices ",
                                OnnxShapeText(idx.shape), " must have the same rank (>= 1)"));
  }
  absl::StatusOr<int> a = NormalisedAxis(p.axis, static_cast<int>(x.shape.size()));
  if (!a.ok()) return a.status();
  const size_t ax = static_cast<size_t>(*a);
  for (size_t d = 0; d < x.shape.size(); ++d) {
    if (d != ax && idx.shape[d] > x.shape[d]) {
      return Invalid(absl::StrCat("indices ", OnnxShapeText(idx.shape), " exceed data ",
                                  OnnxShapeText(x.shape), " along axis ", d));
    }
  }
  const int64_t dim = x.shape[ax];
  for (int64_t v : idx.i) {
    if (v < -dim || v >= dim) {
      return Invalid(absl::StrCat("index ", v, " is out of range for axis ", ax, " of size ", dim));
    }
  }
  out->shape = idx.shape;
  if (absl::Status s = Prepare(x.is_int, out); !s.ok()) return s;
  const Dims xs = Strides(x.shape);
  Dims base = xs;
  base[ax] = 0;  // the axis' coordinate comes from the index
  ForEachStrided(idx.shape, base, base, idx.size(), [&](int64_t k, int64_t off, int64_t) {
    const int64_t v = idx.i[static_cast<size_t>(k)];
    CopyElement(x, off + (v < 0 ? v + dim : v) * xs[ax], out, k);
  });
  return absl::OkStatus();
}

// The axes of a Squeeze/Unsqueeze/Reduce node: the attribute (older opsets) or input 1 (newer).
// Returns false in *given when neither names any.
absl::Status AxesOf(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                    const std::vector<int64_t>** axes, bool* given) {
  *given = false;
  if (p.has_axes) {
    *axes = &p.axes;
    *given = true;
  } else if (in.size() > 1 && in[1] != nullptr) {
    if (absl::Status s = RequireInt(in[1], 1, "the axes"); !s.ok()) return s;
    *axes = &in[1]->i;
    *given = true;
  }
  return absl::OkStatus();
}

// Marks the normalised `axes` (for `rank`) in *mask, refusing duplicates.
absl::Status MaskAxes(const std::vector<int64_t>& axes, int rank,
                      std::array<bool, kMaxOnnxRank>* mask) {
  mask->fill(false);
  for (int64_t axis : axes) {
    absl::StatusOr<int> a = NormalisedAxis(axis, rank);
    if (!a.ok()) return a.status();
    if ((*mask)[static_cast<size_t>(*a)]) return Invalid(absl::StrCat("axis ", axis, " repeats"));
    (*mask)[static_cast<size_t>(*a)] = true;
  }
  return absl::OkStatus();
}

absl::Status Unsqueeze(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                       OnnxTensor* out) {
  const std::vector<int64_t>* axes = nullptr;
  bool given = false;
  if (absl::Status s = AxesOf(p, in, &axes, &given); !s.ok()) return s;
  if (!given) return Invalid("the axes are missing");
  const OnnxTensor& x = *in[0];
  const size_t rank = x.shape.size() + axes->size();
  if (rank > static_cast<size_t>(kMaxOnnxRank)) {
    return Invalid(absl::StrCat("rank ", rank, " exceeds the limit ", kMaxOnnxRank));
  }
  std::array<bool, kMaxOnnxRank> mask;
  if (absl::Status s = MaskAxes(*axes, static_cast<int>(rank), &mask); !s.ok()) return s;
  out->shape.resize(rank);
  size_t next = 0;
  for (size_t k = 0; k < rank; ++k) out->shape[k] = mask[k] ? 1 : x.shape[next++];
  CopyValues(x, out);
  return absl::OkStatus();
}

absl::Status Squeeze(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                     OnnxTensor* out) {
  const std::vector<int64_t>* axes = nullptr;
  bool given = false;
  if (absl::Status s = AxesOf(p, in, &axes, &given); !s.ok()) return s;
  const OnnxTensor& x = *in[0];
  std::array<bool, kMaxOnnxRank> mask;
  mask.fill(false);
  if (given) {
    if (absl::Status s = MaskAxes(*axes, static_cast<int>(x.shape.size()), &mask); !s.ok()) {
      return s;
    }
  }
  out->shape.clear();
  for (size_t k = 0; k < x.shape.size(); ++k) {
    const bool drop = given ? mask[k] : x.shape[k] == 1;
    if (drop && x.shape[k] != 1) {
      return Invalid(absl::StrCat("axis ", k, " of ", OnnxShapeText(x.shape), " has size ",
                                  x.shape[k], "; only size-1 axes squeeze"));
    }
    if (!drop) out->shape.push_back(x.shape[k]);
  }
  CopyValues(x, out);
  return absl::OkStatus();
}

// out[k] = x at the broadcast position of k (x's shape broadcasts to out->shape, set).
absl::Status BroadcastCopy(const OnnxTensor& x, OnnxTensor* out) {
  if (absl::Status s = Prepare(x.is_int, out); !s.ok()) return s;
  const Dims sx = BroadcastStrides(x.shape, out->shape);
  ForEachStrided(out->shape, sx, sx, out->size(),
                 [&](int64_t k, int64_t ix, int64_t) { CopyElement(x, ix, out, k); });
  return absl::OkStatus();
}

absl::Status Expand(const OnnxTensor& x, const OnnxTensor* shape, OnnxTensor* out) {
  if (absl::Status s = RequireInt(shape, 1, "the shape"); !s.ok()) return s;
  if (absl::Status s = BroadcastShape(x.shape, shape->i, &out->shape); !s.ok()) return s;
  return BroadcastCopy(x, out);
}

absl::Status ConstantOfShape(const OnnxNodeParams& p, const OnnxTensor* shape, OnnxTensor* out) {
  if (absl::Status s = RequireInt(shape, 0, "the shape"); !s.ok()) return s;
  for (int64_t d : shape->i) {
    if (d < 0) return Invalid(absl::StrCat("the shape ", OnnxShapeText(shape->i), " is negative"));
  }
  out->shape = shape->i;
  const bool is_int = p.value.is_int;
  if (absl::Status s = Prepare(is_int, out); !s.ok()) return s;
  if (is_int) {
    std::fill(out->i.begin(), out->i.end(), p.value.i.empty() ? 0 : p.value.i[0]);
  } else {
    std::fill(out->f.begin(), out->f.end(), p.value.f.empty() ? 0.0f : p.value.f[0]);
  }
  return absl::OkStatus();
}

absl::Status Slice(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                   OnnxTensor* out) {
  const OnnxTensor& x = *in[0];
  const std::vector<int64_t>* starts = &p.starts;
  const std::vector<int64_t>* ends = &p.ends;
  const std::vector<int64_t>* axes = p.has_axes ? &p.axes : nullptr;
  const std::vector<int64_t>* steps = nullptr;
  if (p.opset >= 10) {
    if (in.size() < 3) return Invalid("starts and ends (inputs 1 and 2) are required");
    if (absl::Status s = RequireInt(in[1], 1, "starts"); !s.ok()) return s;
    if (absl::Status s = RequireInt(in[2], 2, "ends"); !s.ok()) return s;
    starts = &in[1]->i;
    ends = &in[2]->i;
    axes = nullptr;
    if (in.size() > 3 && in[3] != nullptr) {
      if (absl::Status s = RequireInt(in[3], 3, "axes"); !s.ok()) return s;
      axes = &in[3]->i;
    }
    if (in.size() > 4 && in[4] != nullptr) {
      if (absl::Status s = RequireInt(in[4], 4, "steps"); !s.ok()) return s;
      steps = &in[4]->i;
    }
  }
  const size_t n = starts->size();
  if (ends->size() != n || (axes != nullptr && axes->size() != n) ||
      (steps != nullptr && steps->size() != n)) {
    return Invalid("starts, ends, axes and steps must have the same length");
  }
  const int rank = static_cast<int>(x.shape.size());
  Dims start{}, step{};
  out->shape = x.shape;
  for (int d = 0; d < rank; ++d) step[static_cast<size_t>(d)] = 1;
  std::array<bool, kMaxOnnxRank> seen{};
  for (size_t k = 0; k < n; ++k) {
    absl::StatusOr<int> a =
        NormalisedAxis(axes != nullptr ? (*axes)[k] : static_cast<int64_t>(k), rank);
    if (!a.ok()) return a.status();
    const size_t d = static_cast<size_t>(*a);
    if (seen[d]) return Invalid(absl::StrCat("axis ", d, " repeats"));
    seen[d] = true;
    const int64_t dim = x.shape[d];
    const int64_t st = steps != nullptr ? (*steps)[k] : 1;
    if (st == 0) return Invalid("a step is 0");
    if (st == std::numeric_limits<int64_t>::min()) return Invalid("a step is out of range");
    int64_t b = (*starts)[k], e = (*ends)[k];
    if (b < 0) b += dim;
    if (e < 0) e += dim;
    int64_t count = 0;
    if (dim == 0) {
      count = 0;
    } else if (st > 0) {
      b = std::clamp<int64_t>(b, 0, dim);
      e = std::clamp<int64_t>(e, 0, dim);
      count = e > b ? (e - b + st - 1) / st : 0;
    } else {
      b = std::clamp<int64_t>(b, 0, dim - 1);
      e = std::clamp<int64_t>(e, -1, dim - 1);
      count = b > e ? (b - e - st - 1) / -st : 0;
    }
    out->shape[d] = count;
    start[d] = b;
    // A step longer than the axis takes one element either way; bounding it keeps the strides
    // below overflow.
    step[d] = std::clamp<int64_t>(st, -std::max<int64_t>(dim, 1), std::max<int64_t>(dim, 1));
  }
  if (absl::Status s = Prepare(x.is_int, out); !s.ok()) return s;
  const Dims xs = Strides(x.shape);
  Dims so{};
  int64_t base = 0;
  for (size_t d = 0; d < x.shape.size(); ++d) {
    so[d] = xs[d] * step[d];
    base += start[d] * xs[d];
  }
  ForEachStrided(out->shape, so, so, out->size(),
                 [&](int64_t k, int64_t off, int64_t) { CopyElement(x, base + off, out, k); });
  return absl::OkStatus();
}

absl::Status Reduce(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                    OnnxTensor* out) {
  const OnnxTensor& x = *in[0];
  if (absl::Status s = RequireFloat(x, 0); !s.ok()) return s;
  const std::vector<int64_t>* axes = nullptr;
  bool given = false;
  if (absl::Status s = AxesOf(p, in, &axes, &given); !s.ok()) return s;
  if (given && axes->empty()) given = false;
  if (!given && p.noop_with_empty_axes) {
    out->shape = x.shape;
    CopyValues(x, out);
    return absl::OkStatus();
  }
  const int rank = static_cast<int>(x.shape.size());
  std::array<bool, kMaxOnnxRank> mask;
  if (given) {
    if (absl::Status s = MaskAxes(*axes, rank, &mask); !s.ok()) return s;
  } else {
    mask.fill(true);
  }
  // Kept dimensions (the output's, in order) and reduced ones, with x's strides.
  const Dims xs = Strides(x.shape);
  std::vector<int64_t>& shape = out->shape;
  shape.clear();
  Dims kept_strides{}, red_shape{}, red_strides{};
  size_t nk = 0, nr = 0;
  int64_t red_count = 1;
  for (size_t d = 0; d < x.shape.size(); ++d) {
    if (mask[d]) {
      red_shape[nr] = x.shape[d];
      red_strides[nr++] = xs[d];
      red_count *= x.shape[d];
      if (p.keepdims) shape.push_back(1);
    } else {
      kept_strides[nk++] = xs[d];
      shape.push_back(x.shape[d]);
    }
  }
  if (red_count == 0 && (p.op == OnnxOp::kReduceMax || p.op == OnnxOp::kReduceLogSumExp ||
                         p.op == OnnxOp::kReduceMean)) {
    return Invalid("the reduced axes are empty");
  }
  if (absl::Status s = Prepare(false, out); !s.ok()) return s;
  // The kept dimensions' sizes without the keepdims 1s, for the outer odometer.
  Dims kept_shape{};
  for (size_t d = 0, j = 0; d < x.shape.size(); ++d) {
    if (!mask[d]) kept_shape[j++] = x.shape[d];
  }
  // Calls f(offset) for every reduced position under `base`.
  auto for_reduced = [&](int64_t base, auto f) {
    Dims index{};
    int64_t off = base;
    for (int64_t k = 0; k < red_count; ++k) {
      f(x.f[static_cast<size_t>(off)]);
      for (size_t d = nr; d-- > 0;) {
        ++index[d];
        off += red_strides[d];
        if (index[d] < red_shape[d]) break;
        off -= red_strides[d] * index[d];
        index[d] = 0;
      }
    }
  };
  Dims index{};
  int64_t base = 0;
  for (size_t e = 0; e < out->f.size(); ++e) {
    float r = 0.0f;
    switch (p.op) {
      case OnnxOp::kReduceSum:
        for_reduced(base, [&](float v) { r += v; });
        break;
      case OnnxOp::kReduceMean:
        for_reduced(base, [&](float v) { r += v; });
        r /= static_cast<float>(red_count);
        break;
      case OnnxOp::kReduceMax:
        r = -std::numeric_limits<float>::infinity();
        for_reduced(base, [&](float v) { r = std::max(r, v); });
        break;
      default: {
        float mx = -std::numeric_limits<float>::infinity();
        for_reduced(base, [&](float v) { mx = std::max(mx, v); });
        if (std::isinf(mx)) {
          r = mx;
          break;
        }
        for_reduced(base, [&](float v) { r += std::exp(v - mx); });
        r = mx + std::log(r);
        break;
      }
    }
    out->f[e] = r;
    for (size_t d = nk; d-- > 0;) {
      ++index[d];
      base += kept_strides[d];
      if (index[d] < kept_shape[d]) break;
      base -= kept_strides[d] * index[d];
      index[d] = 0;
    }
  }
  return absl::OkStatus();
}

}  // namespace

const OnnxOpInfo* FindOnnxOp(const std::string& op_type) {
  for (const OnnxOpInfo& o : Ops()) {
    if (op_type == o.name) return &o;
  }
  return nullptr;
}

const std::string& SupportedOnnxOps() {
  static const std::string names = [] {
    std::vector<std::string> n;
    for (const OnnxOpInfo& o : Ops()) n.emplace_back(o.name);
    return absl::StrJoin(n, ", ");
  }();
  return names;
}

absl::StatusOr<OnnxTensor> ReadOnnxTensor(const onnx::TensorProto& t, const std::string& where) {
  auto invalid = [&](const std::string& problem) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": ", problem));
  };
  if (t.data_location() == onnx::TensorProto::EXTERNAL) {
    return invalid("external data is not supported; store the weights inside the model");
  }
  OnnxTensor out;
  out.shape.assign(t.dims().begin(), t.dims().end());
  absl::StatusOr<int64_t> n = OnnxCheckedSize(out.shape);
  if (!n.ok()) return invalid(std::string(n.status().message()));
  const size_t count = static_cast<size_t>(*n);
  const std::string& raw = t.raw_data();
  if (t.data_type() == onnx::TensorProto::FLOAT) {
    out.f.resize(count);
    if (!raw.empty()) {
      if (raw.size() != count * sizeof(float)) {
        return invalid(absl::StrCat("raw_data has ", raw.size(), " bytes; shape ",
                                    OnnxShapeText(out.shape), " needs ", count * sizeof(float)));
      }
      // ONNX stores raw data little-endian, as every platform xrl builds on.
      std::memcpy(out.f.data(), raw.data(), raw.size());
    } else if (static_cast<size_t>(t.float_data_size()) == count) {
      std::copy(t.float_data().begin(), t.float_data().end(), out.f.begin());
    } else {
      return invalid(absl::StrCat("has ", t.float_data_size(), " float values; shape ",
                                  OnnxShapeText(out.shape), " needs ", count));
    }
    return out;
  }
  if (t.data_type() == onnx::TensorProto::INT64 || t.data_type() == onnx::TensorProto::INT32) {
    const bool is64 = t.data_type() == onnx::TensorProto::INT64;
    out.is_int = true;
    out.i.resize(count);
    const size_t width = is64 ? 8 : 4;
    if (!raw.empty()) {
      if (raw.size() != count * width) {
        return invalid(absl::StrCat("raw_data has ", raw.size(), " bytes; shape ",
                                    OnnxShapeText(out.shape), " needs ", count * width));
      }
      for (size_t k = 0; k < count; ++k) {
        if (is64) {
          std::memcpy(&out.i[k], raw.data() + k * 8, 8);
        } else {
          int32_t v = 0;
          std::memcpy(&v, raw.data() + k * 4, 4);
          out.i[k] = v;
        }
      }
    } else if (is64 && static_cast<size_t>(t.int64_data_size()) == count) {
      std::copy(t.int64_data().begin(), t.int64_data().end(), out.i.begin());
    } else if (!is64 && static_cast<size_t>(t.int32_data_size()) == count) {
      std::copy(t.int32_data().begin(), t.int32_data().end(), out.i.begin());
    } else {
      return invalid(absl::StrCat("has ", is64 ? t.int64_data_size() : t.int32_data_size(),
                                  " integer values; shape ", OnnxShapeText(out.shape), " needs ",
                                  count));
    }
    return out;
  }
  return invalid(absl::StrCat("has data type ", onnx::TensorProto_DataType_Name(t.data_type()),
                              "; only FLOAT, INT64 and INT32 are supported"));
}

absl::StatusOr<OnnxNodeParams> ReadOnnxNodeParams(const onnx::NodeProto& node,
                                                  const OnnxOpInfo& info, int64_t opset) {
  OnnxNodeParams p;
  p.op = info.op;
  p.opset = opset;
  if (p.op == OnnxOp::kSoftmax || p.op == OnnxOp::kLogSoftmax) p.axis = opset < 13 ? 1 : -1;
  if (p.op == OnnxOp::kFlatten) p.axis = 1;
  if (p.op == OnnxOp::kLeakyRelu) p.alpha = 0.01f;
  if (p.op == OnnxOp::kConstantOfShape) {
    p.value.shape = {1};
    p.value.f = {0.0f};
  }
  const std::vector<std::string> allowed = AttributesOf(p.op);
  bool has_axis = false, has_to = false, has_value = false;
  for (const onnx::AttributeProto& a : node.attribute()) {
    const std::string& name = a.name();
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      return Invalid(
          absl::StrCat("attribute '", name, "' is not supported (the op's: ",
                       allowed.empty() ? std::string("none") : absl::StrJoin(allowed, ", "), ")"));
    }
    const onnx::AttributeProto::AttributeType want = TypeOfAttribute(name);
    if (a.type() != want) {
      return Invalid(absl::StrCat("attribute '", name, "' must be ", TypeName(want)));
    }
    const bool legacy_axes =
        (p.op == OnnxOp::kSqueeze || p.op == OnnxOp::kUnsqueeze || p.op == OnnxOp::kReduceSum)
            ? opset < 13
        : p.op == OnnxOp::kSlice ? opset < 10
                                 : opset < 18;
    const bool legacy_slice = p.op == OnnxOp::kSlice && opset < 10;
    if ((name == "axes" && !legacy_axes) ||
        ((name == "starts" || name == "ends") && !legacy_slice) ||
        ((name == "min" || name == "max") && opset >= 11)) {
      return Invalid(absl::StrCat("attribute '", name, "' is an input at opset ", opset));
    }
    if (name == "alpha") p.alpha = a.f();
    if (name == "beta") p.beta = a.f();
    if (name == "min") p.clip_min = a.f();
    if (name == "max") p.clip_max = a.f();
    if (name == "transA") p.trans_a = a.i() != 0;
    if (name == "transB") p.trans_b = a.i() != 0;
    if (name == "axis") {
      p.axis = a.i();
      has_axis = true;
    }
    if (name == "keepdims") p.keepdims = a.i() != 0;
    if (name == "select_last_index") p.select_last = a.i() != 0;
    if (name == "allowzero") p.allowzero = a.i() != 0;
    if (name == "noop_with_empty_axes") p.noop_with_empty_axes = a.i() != 0;
    if (name == "to") {
      p.cast_to = a.i();
      has_to = true;
    }
    if (name == "start") p.shape_start = a.i();
    if (name == "end") p.shape_end = a.i();
    if (name == "axes") {
      p.axes.assign(a.ints().begin(), a.ints().end());
      p.has_axes = true;
    }
    if (name == "starts") p.starts.assign(a.ints().begin(), a.ints().end());
    if (name == "ends") p.ends.assign(a.ints().begin(), a.ints().end());
    if (name == "value") {
      absl::StatusOr<OnnxTensor> t = ReadOnnxTensor(a.t(), "attribute 'value'");
      if (!t.ok()) return t.status();
      p.value = *std::move(t);
      has_value = true;
    }
    if (name == "value_float" || name == "value_int") {
      p.value = OnnxTensor{};
      p.value.is_int = name == "value_int";
      if (p.value.is_int) {
        p.value.i = {a.i()};
      } else {
        p.value.f = {a.f()};
      }
      has_value = true;
    }
    if (name == "value_floats" || name == "value_ints") {
      p.value = OnnxTensor{};
      p.value.is_int = name == "value_ints";
      if (p.value.is_int) {
        p.value.i.assign(a.ints().begin(), a.ints().end());
      } else {
        p.value.f.assign(a.floats().begin(), a.floats().end());
      }
      p.value.shape = {p.value.size()};
      if (p.value.size() > kMaxOnnxTensorElements) return Invalid("attribute is too large");
      has_value = true;
    }
  }
  if (p.op == OnnxOp::kConcat && !has_axis) return Invalid("attribute 'axis' is required");
  if (p.op == OnnxOp::kCast && !has_to) return Invalid("attribute 'to' is required");
  if (p.op == OnnxOp::kConstant && !has_value) {
    return Invalid("needs one of the attributes value, value_float(s), value_int(s)");
  }
  if (p.op == OnnxOp::kConstantOfShape && p.value.size() != 1) {
    return Invalid("attribute 'value' must hold one element");
  }
  if (p.op == OnnxOp::kSlice && opset < 10 && p.starts.size() != p.ends.size()) {
    return Invalid("attributes 'starts' and 'ends' must have the same length");
  }
  return p;
}

bool IsStaticOnnxInput(OnnxOp op, int input) {
  switch (op) {
    case OnnxOp::kReshape:
    case OnnxOp::kExpand:
    case OnnxOp::kGather:
    case OnnxOp::kGatherElements:
    case OnnxOp::kSqueeze:
    case OnnxOp::kUnsqueeze:
    case OnnxOp::kReduceLogSumExp:
    case OnnxOp::kReduceMax:
    case OnnxOp::kReduceMean:
    case OnnxOp::kReduceSum:
      return input == 1;
    case OnnxOp::kConstantOfShape:
      return input == 0;
    case OnnxOp::kSlice:
      return input >= 1;
    default:
      return false;
  }
}

absl::Status EvalOnnxOp(const OnnxNodeParams& p, std::span<const OnnxTensor* const> in,
                        OnnxTensor* out) {
  // Invariant: the interpreter passes inputs in [min_inputs, max_inputs], nullptr only for
  // optional ones (Gemm's C, Clip's bounds, Slice's axes and steps, the axes inputs).
  auto opt = [&](size_t j) { return j < in.size() ? in[j] : nullptr; };
  switch (p.op) {
    case OnnxOp::kGemm:
      return Gemm(p, *in[0], *in[1], opt(2), out);
    case OnnxOp::kMatMul:
      return MatMul(p, *in[0], *in[1], p.matmul_bias ? opt(2) : nullptr, out);
    case OnnxOp::kAdd:
    case OnnxOp::kSub:
    case OnnxOp::kMul:
    case OnnxOp::kDiv:
    case OnnxOp::kPow:
      return Binary(p, *in[0], *in[1], out);
    case OnnxOp::kNeg:
      if (in[0]->is_int) {
        out->shape = in[0]->shape;
        CopyValues(*in[0], out);
        for (int64_t& v : out->i) v = Wrap(0 - static_cast<uint64_t>(v));
        return absl::OkStatus();
      }
      return Unary(p, *in[0], out);
    case OnnxOp::kAbs:
    case OnnxOp::kSqrt:
    case OnnxOp::kExp:
    case OnnxOp::kLog:
    case OnnxOp::kTanh:
    case OnnxOp::kRelu:
    case OnnxOp::kSigmoid:
    case OnnxOp::kElu:
    case OnnxOp::kLeakyRelu:
      return Unary(p, *in[0], out);
    case OnnxOp::kSoftmax:
    case OnnxOp::kLogSoftmax:
      return Softmax(p, *in[0], out);
    case OnnxOp::kArgMax:
      return ArgMax(p, *in[0], out);
    case OnnxOp::kFlatten:
      return Flatten(p, *in[0], out);
    case OnnxOp::kReshape:
      return Reshape(p, *in[0], in[1], out);
    case OnnxOp::kIdentity:
      out->shape = in[0]->shape;
      CopyValues(*in[0], out);
      return absl::OkStatus();
    case OnnxOp::kClip:
      return Clip(p, in, out);
    case OnnxOp::kConcat:
      return Concat(p, in, out);
    case OnnxOp::kCast:
      return Cast(p, *in[0], out);
    case OnnxOp::kConstant:
      out->shape = p.value.shape;
      CopyValues(p.value, out);
      return absl::OkStatus();
    case OnnxOp::kShape:
      return Shape(p, *in[0], out);
    case OnnxOp::kGather:
      return Gather(p, *in[0], *in[1], out);
    case OnnxOp::kGatherElements:
      return GatherElements(p, *in[0], *in[1], out);
    case OnnxOp::kUnsqueeze:
      return Unsqueeze(p, in, out);
    case OnnxOp::kSqueeze:
      return Squeeze(p, in, out);
    case OnnxOp::kExpand:
      return Expand(*in[0], in[1], out);
    case OnnxOp::kConstantOfShape:
      return ConstantOfShape(p, in[0], out);
    case OnnxOp::kSlice:
      return Slice(p, in, out);
    case OnnxOp::kReduceLogSumExp:
    case OnnxOp::kReduceMax:
    case OnnxOp::kReduceMean:
    case OnnxOp::kReduceSum:
      return Reduce(p, in, out);
  }
  return Invalid("unknown op");
}

}  // namespace xrl::exports
