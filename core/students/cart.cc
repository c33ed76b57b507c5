#include "core/students/cart.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/feature_order.h"
#include "core/students/impurity.h"
#include "core/students/split_sort.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// scikit-learn's FEATURE_THRESHOLD (float32) and EPSILON (double machine epsilon).
constexpr float kFeatureThreshold = 1e-7f;
constexpr double kEpsilon = DBL_EPSILON;

// A candidate split of one node.
struct Split {
  int feature = -1;
  int position = 0;  // the node's first `position` rows (in that feature's order) go left
  double threshold = 0.0;
  double proxy = -std::numeric_limits<double>::infinity();
  // Regression only, computed after the search as scikit-learn does: the children's impurity and
  // the weighted impurity decrease.
  double impurity_left = 0.0;
  double impurity_right = 0.0;
  double improvement = 0.0;
};

// The threshold between consecutive distinct sorted values x < next: their midpoint, or x when
// the midpoint rounds to next or overflows (scikit-learn's rule).
double Midpoint(float x, float next) {
  double threshold = static_cast<double>(x) / 2.0 + static_cast<double>(next) / 2.0;
  if (threshold == static_cast<double>(next) || std::isinf(threshold)) {
    threshold = static_cast<double>(x);
  }
  return threshold;
}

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

// What differs between the criteria is a splitter; TreeGrower (below) drives either. A splitter
// holds the rows of every node as contiguous ranges [begin, end) and provides:
//   int features() const;
//   void InitNode(begin, end, parent_impurity, is_root, TreeNode*): the node's samples,
//     weighted_samples, impurity, value (and action);
//   void StartSearch(begin, end, node): per-node setup of the split search;
//   bool SearchFeature(f, begin, end, node, Split* best): improves *best with feature f's
//     candidate thresholds when one is strictly better; false when f is constant in the node;
//   bool Finish(begin, end, node, Split*): whether the best split is made (and its statistics);
//   void Apply(begin, end, split): orders the rows so that the left child's come first.

// Classification (Gini, entropy): every feature's rows presorted once, partitioned at each split;
// the split search scans all positions of a feature in vectorisable passes.
class ClassSplitter {
 public:
  ClassSplitter(const data::Dataset& data, const CartOptions& options, Criterion criterion,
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
        goes_left_(n_) {
    // Per feature, the rows sorted by value (stable: the row index breaks ties, which keeps the
    // order deterministic).
    std::vector<uint32_t> keys(n_);
    std::vector<float> col(n_);
    for (int f = 0; f < d_; ++f) {
      if (cancel != nullptr && cancel->cancelled()) return;  // FitCart checks before growing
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

  int features() const { return d_; }

  void InitNode(int begin, int end, double /*parent_impurity*/, bool /*is_root*/,
                TreeNode* node) const {
    node->value.assign(k_, 0.0);
    const int* ord = &order_[0];
    for (int p = begin; p < end; ++p) node->value[data_.actions[ord[p]]] += Weight(ord[p]);
    node->samples = end - begin;
    for (double c : node->value) node->weighted_samples += c;
    node->impurity = node->weighted_samples > 0
                         ? Impurity(criterion_, node->value, node->weighted_samples)
                         : 0.0;
    node->action = static_cast<int>(std::max_element(node->value.begin(), node->value.end()) -
                                    node->value.begin());
  }

  void StartSearch(int begin, int end, const TreeNode& /*node*/) {
    const int m = end - begin - 1;  // candidate positions: after rows begin .. end-2
    prefix_.resize(static_cast<size_t>(k_) * m);
    w_left_.resize(m);
    sq_left_.resize(m);
    sq_right_.resize(m);
    proxy_.resize(m);
    left_.assign(k_, 0.0);
    right_.assign(k_, 0.0);
  }

  // Two passes over the feature's sorted rows: prefix class counts at every candidate position,
  // then the children's impurity for all positions at once (a loop the compiler vectorises). The
  // arithmetic per position is the same as scikit-learn's.
  bool SearchFeature(int f, int begin, int end, const TreeNode& node, Split* best) {
    const int m = end - begin - 1;
    const int min_leaf = options_.min_samples_leaf;
    const double total = node.weighted_samples;
    const size_t block = static_cast<size_t>(f) * n_;
    const int* ord = &order_[block];
    const float* val = &sorted_values_[block];
    const int* act = &sorted_actions_[block];
    if (val[end - 1] <= val[begin] + kFeatureThreshold) return false;  // constant
    std::vector<double>& left = left_;
    std::vector<double>& right = right_;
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
    const int hi = std::min(m, end - begin - min_leaf);  // positions i < hi keep right >= min_leaf
    for (int i = lo; i < hi; ++i) {
      const float x = val[begin + i];
      const float next = val[begin + i + 1];
      if (next <= x + kFeatureThreshold) continue;  // not between distinct values
      if (w_left_[i] <= 0.0 || total - w_left_[i] <= 0.0) continue;
      if (proxy_[i] > best->proxy) {
        best->proxy = proxy_[i];
        best->feature = f;
        best->position = i + 1;
        best->threshold = Midpoint(x, next);
      }
    }
    return true;
  }

  // Only splits that lower the impurity (beyond rounding) are made.
  bool Finish(int /*begin*/, int /*end*/, const TreeNode& node, Split* best) const {
    const double parent_proxy = -node.weighted_samples * node.impurity;
    if (best->feature >= 0 && !(best->proxy > parent_proxy + 1e-12 * node.weighted_samples)) {
      best->feature = -1;
    }
    return best->feature >= 0;
  }

  // Reorders rows [begin, end) of every feature's order so that the left child's rows come first,
  // each side keeping its sorted order.
  void Apply(int begin, int end, const Split& split) {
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

 private:
  double Weight(int row) const { return weights_.empty() ? 1.0 : weights_[row]; }

  // Children impurity in scikit-learn's form: the split maximising
  // -(w_left * impurity_left + w_right * impurity_right) wins. Used for the criteria other than
  // Gini, whose proxy SearchFeature computes inline.
  double Proxy(const std::vector<double>& left, double w_left, const std::vector<double>& right,
               double w_right) const {
    return -w_left * Impurity(criterion_, left, w_left) -
           w_right * Impurity(criterion_, right, w_right);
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
  // Split-search scratch, reused across nodes.
  std::vector<double> prefix_;  // k_ blocks: left class counts per candidate position
  std::vector<double> w_left_;
  std::vector<double> sq_left_;
  std::vector<double> sq_right_;
  std::vector<double> proxy_;
  std::vector<double> left_;
  std::vector<double> right_;
};

// Regression (squared error), scikit-learn's RegressionCriterion: each node's rows sorted in
// place per feature during its search (SplitSort, from the order the previous feature left), the
// running left-hand sums updated as scikit-learn updates them, the rows partitioned by the best
// split as scikit-learn's splitter partitions them.
class RegressionSplitter {
 public:
  RegressionSplitter(const data::ContinuousDataset& data, const CartOptions& options,
                     std::span<const double> weights)
      : data_(data),
        options_(options),
        n_(data.size()),
        d_(data.obs_dim),
        k_(data.action_dim),
        weights_(weights),
        samples_(n_),
        values_(n_) {
    for (int i = 0; i < n_; ++i) samples_[i] = i;
    for (int i = 0; i < n_; ++i) w_root_ += Weight(i);
  }

  int features() const { return d_; }

  // `parent_impurity`: the node's impurity as its parent's split computed it (ignored for the
  // root, which computes its own).
  void InitNode(int begin, int end, double parent_impurity, bool is_root, TreeNode* node) {
    sums_ = NodeSums(begin, end);
    node->samples = end - begin;
    node->weighted_samples = sums_.w_total;
    node->impurity =
        is_root ? SideImpurity(sums_.sq_total, sums_.total, sums_.w_total) : parent_impurity;
    node->value.resize(k_);
    for (int k = 0; k < k_; ++k) {
      node->value[k] = sums_.w_total > 0.0 ? sums_.total[k] / sums_.w_total : 0.0;
    }
  }

  void StartSearch(int /*begin*/, int /*end*/, const TreeNode& /*node*/) { right_.assign(k_, 0.0); }

  bool SearchFeature(int f, int begin, int end, const TreeNode& /*node*/, Split* best) {
    const int m = end - begin;
    const int min_leaf = options_.min_samples_leaf;
    Sums& sums = sums_;
    SortBy(begin, end, f);
    const std::span<const int> order = std::span<const int>(samples_).subspan(begin, m);
    const float* xf = values_.data() + begin;                  // the node's values of f, ascending
    if (xf[m - 1] <= xf[0] + kFeatureThreshold) return false;  // constant
    ResetLeft(sums);
    int p = 0;
    while (p < m) {
      while (p + 1 < m && xf[p + 1] <= xf[p] + kFeatureThreshold) ++p;
      ++p;
      if (p >= m) break;
      if (p < min_leaf || m - p < min_leaf) continue;
      Update(order, p, sums);
      const double w_right = sums.w_total - sums.w_left;
      if (!(sums.w_left > 0.0) || !(w_right > 0.0)) continue;
      double proxy_left = 0.0, proxy_right = 0.0;
      for (int k = 0; k < k_; ++k) {
        right_[k] = sums.total[k] - sums.left[k];
        proxy_left += sums.left[k] * sums.left[k];
        proxy_right += right_[k] * right_[k];
      }
      const double proxy = proxy_left / sums.w_left + proxy_right / w_right;
      if (proxy > best->proxy) {
        best->proxy = proxy;
        best->feature = f;
        best->position = p;
        best->threshold = Midpoint(xf[p - 1], xf[p]);
      }
    }
    return true;
  }

  // Partitions the node's rows by the best split (left rows first) as scikit-learn does, computes
  // the children's impurity and the improvement as it does after the search, and refuses a split
  // whose impurity decrease is below -DBL_EPSILON.
  bool Finish(int begin, int end, const TreeNode& node, Split* best) {
    if (best->feature < 0) return false;
    Sums& sums = sums_;
    Partition(begin, end, best->feature, best->threshold);
    const std::span<const int> order = std::span<const int>(samples_).subspan(begin, end - begin);
    ResetLeft(sums);
    Update(order, best->position, sums);
    double sq_left = 0.0;
    for (int q = 0; q < best->position; ++q) {
      const double w = Weight(order[q]);
      for (int k = 0; k < k_; ++k) sq_left += w * Y(order[q], k) * Y(order[q], k);
    }
    const double w_right = sums.w_total - sums.w_left;
    for (int k = 0; k < k_; ++k) right_[k] = sums.total[k] - sums.left[k];
    best->impurity_left = SideImpurity(sq_left, sums.left, sums.w_left);
    best->impurity_right = SideImpurity(sums.sq_total - sq_left, right_, w_right);
    const double w = sums.w_total;
    best->improvement = (w / w_root_) * (node.impurity - (w_right / w * best->impurity_right) -
                                         (sums.w_left / w * best->impurity_left));
    return !(best->improvement + kEpsilon < 0.0);
  }

  // Finish has already partitioned the rows.
  void Apply(int /*begin*/, int /*end*/, const Split& /*split*/) {}

 private:
  // scikit-learn's RegressionCriterion state for one node: the node's totals and the running
  // left-hand sums at a split position.
  struct Sums {
    std::vector<double> total;  // sum of w * y per output
    double sq_total = 0.0;      // sum of (w * y) * y over outputs
    double w_total = 0.0;
    std::vector<double> left;
    double w_left = 0.0;
    int pos = 0;
  };

  double Weight(int row) const { return weights_.empty() ? 1.0 : weights_[row]; }
  double Y(int row, int k) const {
    return static_cast<double>(data_.actions[static_cast<size_t>(row) * k_ + k]);
  }
  float X(int row, int f) const { return data_.obs[static_cast<size_t>(row) * d_ + f]; }

  // Totals over samples_[begin, end) in their current order (scikit-learn's criterion init).
  Sums NodeSums(int begin, int end) const {
    Sums s;
    s.total.assign(k_, 0.0);
    s.left.assign(k_, 0.0);
    for (int p = begin; p < end; ++p) {
      const int row = samples_[p];
      const double w = Weight(row);
      for (int k = 0; k < k_; ++k) {
        const double wy = w * Y(row, k);
        s.total[k] += wy;
        s.sq_total += wy * Y(row, k);
      }
      s.w_total += w;
    }
    return s;
  }

  // scikit-learn's update(new_pos) over `order` (the node's rows, sorted): adds rows
  // [pos, new_pos) to the left sums, or, when fewer rows remain to the right, restarts from the
  // totals and subtracts rows [new_pos, m) from the end backwards.
  void Update(std::span<const int> order, int new_pos, Sums& s) const {
    const int m = static_cast<int>(order.size());
    if (new_pos - s.pos <= m - new_pos) {
      for (int q = s.pos; q < new_pos; ++q) {
        const double w = Weight(order[q]);
        for (int k = 0; k < k_; ++k) s.left[k] += w * Y(order[q], k);
        s.w_left += w;
      }
    } else {
      s.left = s.total;
      s.w_left = s.w_total;
      for (int q = m - 1; q >= new_pos; --q) {
        const double w = Weight(order[q]);
        for (int k = 0; k < k_; ++k) s.left[k] -= w * Y(order[q], k);
        s.w_left -= w;
      }
    }
    s.pos = new_pos;
  }

  static void ResetLeft(Sums& s) {
    std::fill(s.left.begin(), s.left.end(), 0.0);
    s.w_left = 0.0;
    s.pos = 0;
  }

  // Sorts samples_[begin, end) by feature f in place as scikit-learn does (its sort, from the
  // rows' current order), leaving the sorted values in values_[begin, end).
  void SortBy(int begin, int end, int f) {
    for (int p = begin; p < end; ++p) values_[p] = X(samples_[p], f);
    SplitSort(std::span<float>(values_).subspan(begin, end - begin),
              std::span<int>(samples_).subspan(begin, end - begin));
  }

  // scikit-learn's final partition of samples_[begin, end): rows with x[feature] <= threshold
  // first, by swapping each row that goes right with the last unexamined one.
  void Partition(int begin, int end, int feature, double threshold) {
    int p = begin;
    int partition_end = end;
    while (p < partition_end) {
      if (static_cast<double>(X(samples_[p], feature)) <= threshold) {
        ++p;
      } else {
        --partition_end;
        std::swap(samples_[p], samples_[partition_end]);
      }
    }
  }

  // Mean squared error of one side given its sums: sq / w - sum_k (sum_k / w)^2, per output.
  double SideImpurity(double sq, const std::vector<double>& sum, double w) const {
    double impurity = sq / w;
    for (int k = 0; k < k_; ++k) impurity -= std::pow(sum[k] / w, 2.0);
    return impurity / k_;
  }

  const data::ContinuousDataset& data_;
  const CartOptions& options_;
  const int n_;
  const int d_;
  const int k_;
  std::span<const double> weights_;
  double w_root_ = 0.0;
  // Invariant: every node's rows are a contiguous range of samples_, in the order scikit-learn's
  // splitter leaves them in; after a split the left child's rows come first.
  std::vector<int> samples_;
  std::vector<float> values_;  // scikit-learn's feature_values: the sorted values per node range
  // The node being split (InitNode's; a child's InitNode replaces it once the parent is split).
  Sums sums_;
  std::vector<double> right_;
};

// Grows the tree depth first (left child first, so node indices follow scikit-learn's order) with
// either splitter; the stopping rules and the per-node feature loop live here, once.
template <typename Splitter>
class TreeGrower {
 public:
  TreeGrower(Splitter& splitter, const CartOptions& options, int rows,
             const util::CancelToken* cancel)
      : splitter_(splitter),
        options_(options),
        rows_(rows),
        cancel_(cancel),
        feature_order_(splitter.features(), static_cast<uint32_t>(options.random_state)) {}

  // True once the token is set; the tree grown so far is then incomplete and must be dropped.
  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }

  std::vector<TreeNode> Grow() {
    Grow(0, rows_, 0, 0.0, /*is_root=*/true, 0);
    return std::move(nodes_);
  }

 private:
  // Adds the node for rows [begin, end) and, recursively, its subtree. `known_constants`:
  // FeatureOrder's count of features constant on an ancestor's rows.
  int Grow(int begin, int end, int depth, double parent_impurity, bool is_root,
           int known_constants) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    splitter_.InitNode(begin, end, parent_impurity, is_root, &nodes_.back());
    const TreeNode& node = nodes_[index];
    const bool is_leaf = depth >= options_.max_depth || node.samples < options_.min_samples_split ||
                         node.samples < 2 * options_.min_samples_leaf ||
                         node.impurity <= kEpsilon || !(node.weighted_samples > 0.0);
    if (is_leaf || Cancelled()) return index;
    int child_constants = 0;
    Split split = BestSplit(begin, end, node, known_constants, &child_constants);
    if (!splitter_.Finish(begin, end, node, &split)) return index;
    splitter_.Apply(begin, end, split);
    nodes_[index].feature = split.feature;
    nodes_[index].threshold = split.threshold;
    const int mid = begin + split.position;
    const int left = Grow(begin, mid, depth + 1, split.impurity_left, false, child_constants);
    const int right = Grow(mid, end, depth + 1, split.impurity_right, false, child_constants);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  // The per-node feature loop: features in scikit-learn's order (FeatureOrder), the first
  // strictly better split kept, so ties go to the feature scikit-learn tries first. Sets
  // *child_constants to the children's known_constants.
  Split BestSplit(int begin, int end, const TreeNode& node, int known_constants,
                  int* child_constants) {
    Split best;
    splitter_.StartSearch(begin, end, node);
    feature_order_.BeginNode(known_constants);
    for (int f = feature_order_.Next(); f >= 0 && !Cancelled(); f = feature_order_.Next()) {
      if (!splitter_.SearchFeature(f, begin, end, node, &best)) feature_order_.MarkConstant();
    }
    *child_constants = feature_order_.EndNode();
    return best;
  }

  Splitter& splitter_;
  const CartOptions& options_;
  const int rows_;
  const util::CancelToken* cancel_;  // may be null
  FeatureOrder feature_order_;       // scikit-learn's splitter state, across nodes
  std::vector<TreeNode> nodes_;
};

// The options (for the kind), the dataset, at least one row, and the weights.
template <typename Space, typename Data>
absl::Status CheckFitInputs(const Data& data, const CartOptions& options,
                            std::span<const double> weights) {
  if (absl::Status s = options.ValidateFor<Space>(); !s.ok()) return s;
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  if (data.size() == 0) return absl::InvalidArgumentError("cannot fit a tree to zero rows");
  return data::ValidateWeights(data, weights);
}

absl::Status CancelledFit() { return absl::CancelledError("cancelled while fitting the tree"); }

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
  if (absl::Status s = ValidateRandomState(random_state); !s.ok()) return s;
  return ParseCriterion(criterion).status();
}

template <rl::ActionSpace Space>
absl::Status CartOptions::ValidateFor() const {
  if (absl::Status s = Validate(); !s.ok()) return s;
  const bool regression = *ParseCriterion(criterion) == Criterion::kSquaredError;
  if constexpr (Space::kContinuous) {
    if (!regression) {
      return absl::InvalidArgumentError(absl::StrCat(
          "criterion = '", criterion,
          "' is for classification trees; a continuous-action dataset takes squared_error"));
    }
    if (merge_same_action_leaves) {
      return absl::InvalidArgumentError(
          "merge_same_action_leaves = true is only for discrete-action datasets (a regression "
          "tree's leaves differ)");
    }
  } else if (regression) {
    return absl::InvalidArgumentError(
        "criterion = 'squared_error' is for regression trees; a discrete-action dataset takes "
        "gini or entropy");
  }
  return absl::OkStatus();
}

template absl::Status CartOptions::ValidateFor<rl::Discrete>() const;
template absl::Status CartOptions::ValidateFor<rl::Box>() const;

CartOptions RegressionCartDefaults() {
  CartOptions o;
  o.criterion = "squared_error";
  return o;
}

nlohmann::json ToJson(const CartOptions& o) {
  return {{"max_depth", o.max_depth},
          {"min_samples_split", o.min_samples_split},
          {"min_samples_leaf", o.min_samples_leaf},
          {"criterion", o.criterion},
          {"merge_same_action_leaves", o.merge_same_action_leaves},
          {"random_state", o.random_state}};
}

absl::Status ApplyJson(const nlohmann::json& j, CartOptions* o) {
  CartOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("max_depth", &read.max_depth);
  r.ReadOptional("min_samples_split", &read.min_samples_split);
  r.ReadOptional("min_samples_leaf", &read.min_samples_leaf);
  r.ReadOptional("criterion", &read.criterion);
  r.ReadOptional("merge_same_action_leaves", &read.merge_same_action_leaves);
  r.ReadOptional("random_state", &read.random_state);
  r.RejectUnknownKeys();
  if (r.ok()) *o = std::move(read);
  return r.status();
}

absl::StatusOr<DecisionTree> FitCart(const data::Dataset& data, const CartOptions& options,
                                     std::span<const double> weights,
                                     const util::CancelToken* cancel) {
  if (absl::Status s = CheckFitInputs<rl::Discrete>(data, options, weights); !s.ok()) return s;
  ClassSplitter splitter(data, options, *ParseCriterion(options.criterion), weights, cancel);
  TreeGrower<ClassSplitter> grower(splitter, options, data.size(), cancel);
  if (grower.Cancelled()) return CancelledFit();
  std::vector<TreeNode> nodes = grower.Grow();
  if (grower.Cancelled()) return CancelledFit();
  DecisionTree tree(data.env_id, data.obs_dim, data.num_actions, std::move(nodes),
                    options.criterion);
  if (options.merge_same_action_leaves) return tree.MergeSameActionLeaves();
  return tree;
}

absl::StatusOr<RegressionTree> FitCart(const data::ContinuousDataset& data,
                                       const CartOptions& options, std::span<const double> weights,
                                       const util::CancelToken* cancel) {
  if (absl::Status s = CheckFitInputs<rl::Box>(data, options, weights); !s.ok()) return s;
  const envs::EnvSpec& spec = **envs::FindEnv(data.env_id);  // checked by Validate
  RegressionSplitter splitter(data, options, weights);
  TreeGrower<RegressionSplitter> grower(splitter, options, data.size(), cancel);
  if (grower.Cancelled()) return CancelledFit();
  std::vector<TreeNode> nodes = grower.Grow();
  if (grower.Cancelled()) return CancelledFit();
  return RegressionTree(data.env_id, data.obs_dim, spec.action_box.low, spec.action_box.high,
                        std::move(nodes));
}

}  // namespace xrl::students
