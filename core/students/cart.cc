#include "core/students/cart.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/students/impurity.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// scikit-learn's FEATURE_THRESHOLD (float32) and EPSILON (double machine epsilon).
constexpr float kFeatureThreshold = 1e-7f;
constexpr double kEpsilon = DBL_EPSILON;

// Maps a float to a uint32 whose unsigned order is the float's order.
uint32_t SortKey(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

// Writes to `out` the indices 0..n-1 ordered by keys (stable: equal keys keep index order), by a
// least-significant-digit radix sort with three 11-bit passes.
void RadixSortIndices(const std::vector<uint32_t>& keys, int* out) {
  const int n = static_cast<int>(keys.size());
  std::vector<int> a(n), b(n);
  for (int i = 0; i < n; ++i) a[i] = i;
  constexpr int kBits = 11;
  constexpr int kBuckets = 1 << kBits;
  std::vector<int> count(kBuckets);
  for (int shift = 0; shift < 32; shift += kBits) {
    std::fill(count.begin(), count.end(), 0);
    for (int i = 0; i < n; ++i) ++count[(keys[a[i]] >> shift) & (kBuckets - 1)];
    int sum = 0;
    for (int& c : count) {
      const int c0 = c;
      c = sum;
      sum += c0;
    }
    for (int i = 0; i < n; ++i) b[count[(keys[a[i]] >> shift) & (kBuckets - 1)]++] = a[i];
    a.swap(b);
  }
  std::copy(a.begin(), a.end(), out);
}

struct Split {
  int feature = -1;
  int position = 0;  // rows [begin, begin + position) go left in that feature's order
  double threshold = 0.0;
  double proxy = -std::numeric_limits<double>::infinity();
};

class Builder {
 public:
  Builder(const data::Dataset& data, const CartOptions& options, Criterion criterion,
          std::span<const double> weights, const util::CancelToken* cancel)
      : data_(data),
        options_(options),
        criterion_(criterion),
        n_(data.size()),
        d_(data.obs_dim),
        k_(data.num_actions),
        weights_(weights),
        order_(static_cast<size_t>(d_) * n_),
        sorted_values_(static_cast<size_t>(d_) * n_),
        sorted_actions_(static_cast<size_t>(d_) * n_),
        scratch_(n_),
        scratch_values_(n_),
        scratch_actions_(n_),
        goes_left_(n_),
        cancel_(cancel) {
    // Per feature, the rows sorted by value (stable: the row index breaks ties, which keeps the
    // order deterministic).
    std::vector<uint32_t> keys(n_);
    std::vector<float> col(n_);
    for (int f = 0; f < d_; ++f) {
      if (Cancelled()) return;  // FitCart checks before building
      for (int i = 0; i < n_; ++i) {
        col[i] = data.obs[static_cast<size_t>(i) * d_ + f];
        keys[i] = SortKey(col[i]);
      }
      int* ord = &order_[static_cast<size_t>(f) * n_];
      RadixSortIndices(keys, ord);
      float* val = &sorted_values_[static_cast<size_t>(f) * n_];
      int* act = &sorted_actions_[static_cast<size_t>(f) * n_];
      for (int p = 0; p < n_; ++p) {
        val[p] = col[ord[p]];
        act[p] = data.actions[ord[p]];
      }
    }
  }

  // True once the token is set; the tree built so far is then incomplete and must be dropped.
  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }

  std::vector<TreeNode> Build() {
    Grow(0, n_, 0);
    return std::move(nodes_);
  }

 private:
  double Weight(int row) const { return weights_.empty() ? 1.0 : weights_[row]; }

  // Adds the node for rows [begin, end) (in every feature's order) and, recursively, its subtree.
  int Grow(int begin, int end, int depth) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    {
      TreeNode& node = nodes_.back();
      node.value.assign(k_, 0.0);
      const int* ord = &order_[0];
      for (int p = begin; p < end; ++p) node.value[data_.actions[ord[p]]] += Weight(ord[p]);
      node.samples = end - begin;
      for (double c : node.value) node.weighted_samples += c;
      node.impurity =
          node.weighted_samples > 0 ? Impurity(criterion_, node.value, node.weighted_samples) : 0.0;
      node.action = static_cast<int>(std::max_element(node.value.begin(), node.value.end()) -
                                     node.value.begin());
    }
    const TreeNode& node = nodes_[index];
    const bool is_leaf = depth >= options_.max_depth || node.samples < options_.min_samples_split ||
                         node.samples < 2 * options_.min_samples_leaf ||
                         node.impurity <= kEpsilon || node.weighted_samples <= 0.0;
    if (is_leaf || Cancelled()) return index;
    const Split split = BestSplit(begin, end, node);
    if (split.feature < 0) return index;
    Partition(begin, end, split);
    nodes_[index].feature = split.feature;
    nodes_[index].threshold = split.threshold;
    const int mid = begin + split.position;
    const int left = Grow(begin, mid, depth + 1);
    const int right = Grow(mid, end, depth + 1);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  // Children impurity in scikit-learn's form: the split maximising
  // -(w_left * impurity_left + w_right * impurity_right) wins. Used for the criteria other than
  // Gini, whose proxy BestSplit computes inline.
  double Proxy(const std::vector<double>& left, double w_left, const std::vector<double>& right,
               double w_right) const {
    return -w_left * Impurity(criterion_, left, w_left) -
           w_right * Impurity(criterion_, right, w_right);
  }

  // Scans every feature's sorted rows in two passes: prefix class counts at every candidate
  // position, then the children's impurity for all positions at once (a loop the compiler
  // vectorises). The arithmetic per position is the same as scikit-learn's.
  Split BestSplit(int begin, int end, const TreeNode& node) {
    Split best;
    const double parent_proxy = -node.weighted_samples * node.impurity;
    const int m = end - begin - 1;  // candidate positions: after rows begin .. end-2
    prefix_.resize(static_cast<size_t>(k_) * m);
    w_left_.resize(m);
    sq_left_.resize(m);
    sq_right_.resize(m);
    proxy_.resize(m);
    std::vector<double> left(k_), right(k_);
    const int min_leaf = options_.min_samples_leaf;
    const double total = node.weighted_samples;
    for (int f = 0; f < d_ && !Cancelled(); ++f) {
      const size_t block = static_cast<size_t>(f) * n_;
      const int* ord = &order_[block];
      const float* val = &sorted_values_[block];
      const int* act = &sorted_actions_[block];
      if (val[end - 1] <= val[begin] + kFeatureThreshold) continue;  // constant
      std::fill(left.begin(), left.end(), 0.0);
      double w_left = 0.0;
      for (int i = 0; i < m; ++i) {
        const int p = begin + i;
        const double w = Weight(ord[p]);
        left[act[p]] += w;
        w_left += w;
        for (int c = 0; c < k_; ++c) prefix_[static_cast<size_t>(c) * m + i] = left[c];
        w_left_[i] = w_left;
      }
      if (criterion_ == Criterion::kGini) {
        std::fill(sq_left_.begin(), sq_left_.end(), 0.0);
        std::fill(sq_right_.begin(), sq_right_.end(), 0.0);
        for (int c = 0; c < k_; ++c) {
          const double* l = &prefix_[static_cast<size_t>(c) * m];
          const double t = node.value[c];
          for (int i = 0; i < m; ++i) {
            const double r = t - l[i];
            sq_left_[i] += l[i] * l[i];
            sq_right_[i] += r * r;
          }
        }
        for (int i = 0; i < m; ++i) {
          const double wl = w_left_[i];
          const double wr = total - wl;
          proxy_[i] = -wl * (1.0 - sq_left_[i] / (wl * wl)) - wr * (1.0 - sq_right_[i] / (wr * wr));
        }
      } else {
        for (int i = 0; i < m; ++i) {
          for (int c = 0; c < k_; ++c) {
            left[c] = prefix_[static_cast<size_t>(c) * m + i];
            right[c] = node.value[c] - left[c];
          }
          const double wl = w_left_[i];
          const double wr = total - wl;
          proxy_[i] = wl > 0.0 && wr > 0.0 ? Proxy(left, wl, right, wr) : 0.0;
        }
      }
      const int lo = std::max(min_leaf - 1, 0);
      const int hi =
          std::min(m, end - begin - min_leaf);  // positions i < hi keep right >= min_leaf
      for (int i = lo; i < hi; ++i) {
        const float x = val[begin + i];
        const float next = val[begin + i + 1];
        if (next <= x + kFeatureThreshold) continue;  // not between distinct values
        if (w_left_[i] <= 0.0 || total - w_left_[i] <= 0.0) continue;
        if (proxy_[i] > best.proxy) {
          best.proxy = proxy_[i];
          best.feature = f;
          best.position = i + 1;
          double threshold = static_cast<double>(x) / 2.0 + static_cast<double>(next) / 2.0;
          if (threshold == static_cast<double>(next) || std::isinf(threshold)) {
            threshold = static_cast<double>(x);
          }
          best.threshold = threshold;
        }
      }
    }
    // Only splits that lower the impurity (beyond rounding) are made.
    if (best.feature >= 0 && !(best.proxy > parent_proxy + 1e-12 * node.weighted_samples)) {
      best.feature = -1;
    }
    return best;
  }

  // Reorders rows [begin, end) of every feature's order so that the left child's rows come first,
  // each side keeping its sorted order.
  void Partition(int begin, int end, const Split& split) {
    const int* split_ord = &order_[static_cast<size_t>(split.feature) * n_];
    for (int p = begin; p < end; ++p) goes_left_[split_ord[p]] = p < begin + split.position;
    for (int f = 0; f < d_; ++f) {
      const size_t block = static_cast<size_t>(f) * n_;
      int* ord = &order_[block];
      float* val = &sorted_values_[block];
      int* act = &sorted_actions_[block];
      int l = begin;
      int r = 0;
      for (int p = begin; p < end; ++p) {
        const int row = ord[p];
        if (goes_left_[row]) {
          ord[l] = row;
          val[l] = val[p];
          act[l] = act[p];
          ++l;
        } else {
          scratch_[r] = row;
          scratch_values_[r] = val[p];
          scratch_actions_[r] = act[p];
          ++r;
        }
      }
      std::copy(scratch_.begin(), scratch_.begin() + r, ord + l);
      std::copy(scratch_values_.begin(), scratch_values_.begin() + r, val + l);
      std::copy(scratch_actions_.begin(), scratch_actions_.begin() + r, act + l);
    }
  }

  const data::Dataset& data_;
  const CartOptions& options_;
  const Criterion criterion_;
  const int n_;
  const int d_;
  const int k_;
  std::span<const double> weights_;
  // d_ blocks of n_ entries: per feature, the rows of each node's range in ascending value order,
  // with their values and actions alongside so the split search reads memory sequentially.
  std::vector<int> order_;
  std::vector<float> sorted_values_;
  std::vector<int> sorted_actions_;
  std::vector<int> scratch_;
  std::vector<float> scratch_values_;
  std::vector<int> scratch_actions_;
  std::vector<unsigned char> goes_left_;
  const util::CancelToken* cancel_;  // may be null
  // Split-search scratch, reused across nodes.
  std::vector<double> prefix_;  // k_ blocks: left class counts per candidate position
  std::vector<double> w_left_;
  std::vector<double> sq_left_;
  std::vector<double> sq_right_;
  std::vector<double> proxy_;
  std::vector<TreeNode> nodes_;
};

}  // namespace

absl::Status CartOptions::Validate() const {
  if (max_depth < 1 || max_depth > 32) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_depth = ", max_depth, " is out of range: allowed 1..32"));
  }
  if (min_samples_split < 2 || min_samples_split > 1000000000) {
    return absl::InvalidArgumentError(absl::StrCat("min_samples_split = ", min_samples_split,
                                                   " is out of range: allowed 2..1000000000"));
  }
  if (min_samples_leaf < 1 || min_samples_leaf > 1000000000) {
    return absl::InvalidArgumentError(absl::StrCat("min_samples_leaf = ", min_samples_leaf,
                                                   " is out of range: allowed 1..1000000000"));
  }
  return ParseCriterion(criterion).status();
}

nlohmann::json ToJson(const CartOptions& o) {
  return {{"max_depth", o.max_depth},
          {"min_samples_split", o.min_samples_split},
          {"min_samples_leaf", o.min_samples_leaf},
          {"criterion", o.criterion},
          {"merge_same_action_leaves", o.merge_same_action_leaves}};
}

absl::Status ApplyJson(const nlohmann::json& j, CartOptions* o) {
  CartOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("max_depth", &read.max_depth);
  r.ReadOptional("min_samples_split", &read.min_samples_split);
  r.ReadOptional("min_samples_leaf", &read.min_samples_leaf);
  r.ReadOptional("criterion", &read.criterion);
  r.ReadOptional("merge_same_action_leaves", &read.merge_same_action_leaves);
  r.RejectUnknownKeys();
  if (r.ok()) *o = std::move(read);
  return r.status();
}

absl::StatusOr<DecisionTree> FitCart(const data::Dataset& data, const CartOptions& options,
                                     std::span<const double> weights,
                                     const util::CancelToken* cancel) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  if (data.size() == 0) return absl::InvalidArgumentError("cannot fit a tree to zero rows");
  if (absl::Status s = data::ValidateWeights(data, weights); !s.ok()) return s;
  const Criterion criterion = *ParseCriterion(options.criterion);
  Builder builder(data, options, criterion, weights, cancel);
  if (builder.Cancelled()) return absl::CancelledError("cancelled while fitting the tree");
  std::vector<TreeNode> nodes = builder.Build();
  if (builder.Cancelled()) return absl::CancelledError("cancelled while fitting the tree");
  DecisionTree tree(data.env_id, data.obs_dim, data.num_actions, std::move(nodes),
                    options.criterion);
  if (options.merge_same_action_leaves) return tree.MergeSameActionLeaves();
  return tree;
}

}  // namespace xrl::students
