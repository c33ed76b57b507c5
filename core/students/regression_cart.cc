#include "core/students/regression_cart.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// scikit-learn's FEATURE_THRESHOLD (float32) and EPSILON (double machine epsilon).
constexpr float kFeatureThreshold = 1e-7f;
constexpr double kEpsilon = DBL_EPSILON;

struct RegressionSplit {
  int feature = -1;
  int position = 0;  // the node's first `position` rows (in that feature's order) go left
  double threshold = 0.0;
  double proxy = -std::numeric_limits<double>::infinity();
  double impurity_left = 0.0;
  double impurity_right = 0.0;
  double improvement = 0.0;
};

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

class RegressionBuilder {
 public:
  RegressionBuilder(const data::ContinuousDataset& data, const RegressionCartOptions& options,
                    std::span<const double> weights)
      : data_(data),
        options_(options),
        n_(data.size()),
        d_(data.obs_dim),
        k_(data.action_dim),
        weights_(weights),
        samples_(n_) {
    for (int i = 0; i < n_; ++i) samples_[i] = i;
    for (int i = 0; i < n_; ++i) w_root_ += Weight(i);
  }

  std::vector<TreeNode> Build() {
    Grow(0, n_, 0, 0.0, /*is_root=*/true);
    return std::move(nodes_);
  }

 private:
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
  void Update(const std::vector<int>& order, int new_pos, Sums& s) const {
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

  // samples_[begin, end) as a new vector, stably sorted by feature f.
  std::vector<int> SortedBy(int begin, int end, int f) const {
    std::vector<int> order(samples_.begin() + begin, samples_.begin() + end);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return X(a, f) < X(b, f); });
    return order;
  }

  // Mean squared error of one side given its sums: sq / w - sum_k (sum_k / w)^2, per output.
  double SideImpurity(double sq, const std::vector<double>& sum, double w) const {
    double impurity = sq / w;
    for (int k = 0; k < k_; ++k) impurity -= std::pow(sum[k] / w, 2.0);
    return impurity / k_;
  }

  RegressionSplit BestSplit(int begin, int end, Sums& sums, double impurity) {
    RegressionSplit best;
    const int m = end - begin;
    const int min_leaf = options_.min_samples_leaf;
    std::vector<double> right(k_);
    for (int f = 0; f < d_; ++f) {
      const std::vector<int> order = SortedBy(begin, end, f);
      if (X(order[m - 1], f) <= X(order[0], f) + kFeatureThreshold) continue;  // constant
      ResetLeft(sums);
      int p = 0;
      while (p < m) {
        while (p + 1 < m && X(order[p + 1], f) <= X(order[p], f) + kFeatureThreshold) ++p;
        ++p;
        if (p >= m) break;
        if (p < min_leaf || m - p < min_leaf) continue;
        Update(order, p, sums);
        const double w_right = sums.w_total - sums.w_left;
        if (!(sums.w_left > 0.0) || !(w_right > 0.0)) continue;
        double proxy_left = 0.0, proxy_right = 0.0;
        for (int k = 0; k < k_; ++k) {
          right[k] = sums.total[k] - sums.left[k];
          proxy_left += sums.left[k] * sums.left[k];
          proxy_right += right[k] * right[k];
        }
        const double proxy = proxy_left / sums.w_left + proxy_right / w_right;
        if (proxy > best.proxy) {
          best.proxy = proxy;
          best.feature = f;
          best.position = p;
          const float lo = X(order[p - 1], f);
          const float hi = X(order[p], f);
          double threshold = static_cast<double>(lo) / 2.0 + static_cast<double>(hi) / 2.0;
          if (threshold == static_cast<double>(hi) || std::isinf(threshold)) {
            threshold = static_cast<double>(lo);
          }
          best.threshold = threshold;
        }
      }
    }
    if (best.feature < 0) return best;
    // Put the node's rows in the split feature's order (left rows first) and compute the
    // children's impurity and the improvement as scikit-learn does after the search.
    const std::vector<int> order = SortedBy(begin, end, best.feature);
    std::copy(order.begin(), order.end(), samples_.begin() + begin);
    ResetLeft(sums);
    Update(order, best.position, sums);
    double sq_left = 0.0;
    for (int q = 0; q < best.position; ++q) {
      const double w = Weight(order[q]);
      for (int k = 0; k < k_; ++k) sq_left += w * Y(order[q], k) * Y(order[q], k);
    }
    const double w_right = sums.w_total - sums.w_left;
    for (int k = 0; k < k_; ++k) right[k] = sums.total[k] - sums.left[k];
    best.impurity_left = SideImpurity(sq_left, sums.left, sums.w_left);
    best.impurity_right = SideImpurity(sums.sq_total - sq_left, right, w_right);
    const double w = sums.w_total;
    best.improvement = (w / w_root_) * (impurity - (w_right / w * best.impurity_right) -
                                        (sums.w_left / w * best.impurity_left));
    return best;
  }

  // Adds the node for samples_[begin, end) and, recursively, its subtree (left first, so node
  // indices follow scikit-learn's depth-first order). `impurity`: the node's impurity as its
  // parent's split computed it (ignored for the root, which computes its own).
  int Grow(int begin, int end, int depth, double impurity, bool is_root) {
    Sums sums = NodeSums(begin, end);
    if (is_root) impurity = SideImpurity(sums.sq_total, sums.total, sums.w_total);
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    {
      TreeNode& node = nodes_.back();
      node.samples = end - begin;
      node.weighted_samples = sums.w_total;
      node.impurity = impurity;
      node.value.resize(k_);
      for (int k = 0; k < k_; ++k) {
        node.value[k] = sums.w_total > 0.0 ? sums.total[k] / sums.w_total : 0.0;
      }
    }
    const int count = end - begin;
    bool is_leaf = depth >= options_.max_depth || count < options_.min_samples_split ||
                   count < 2 * options_.min_samples_leaf || !(sums.w_total > 0.0) ||
                   impurity <= kEpsilon;
    RegressionSplit split;
    if (!is_leaf) {
      split = BestSplit(begin, end, sums, impurity);
      is_leaf = split.feature < 0 || split.improvement + kEpsilon < 0.0;
    }
    if (is_leaf) return index;
    nodes_[index].feature = split.feature;
    nodes_[index].threshold = split.threshold;
    const int mid = begin + split.position;
    const int left = Grow(begin, mid, depth + 1, split.impurity_left, false);
    const int right = Grow(mid, end, depth + 1, split.impurity_right, false);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  const data::ContinuousDataset& data_;
  const RegressionCartOptions& options_;
  const int n_;
  const int d_;
  const int k_;
  std::span<const double> weights_;
  double w_root_ = 0.0;
  // Invariant: every node's rows are a contiguous range of samples_; after a split the left
  // child's rows come first.
  std::vector<int> samples_;
  std::vector<TreeNode> nodes_;
};

}  // namespace

absl::Status RegressionCartOptions::Validate() const {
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
  return absl::OkStatus();
}

nlohmann::json ToJson(const RegressionCartOptions& o) {
  return {{"max_depth", o.max_depth},
          {"min_samples_split", o.min_samples_split},
          {"min_samples_leaf", o.min_samples_leaf}};
}

absl::Status ApplyJson(const nlohmann::json& j, RegressionCartOptions* o) {
  RegressionCartOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("max_depth", &read.max_depth);
  r.ReadOptional("min_samples_split", &read.min_samples_split);
  r.ReadOptional("min_samples_leaf", &read.min_samples_leaf);
  r.RejectUnknownKeys();
  if (r.ok()) *o = std::move(read);
  return r.status();
}

absl::StatusOr<RegressionTree> FitRegressionCart(const data::ContinuousDataset& data,
                                                 const RegressionCartOptions& options,
                                                 std::span<const double> weights) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  if (data.size() == 0) return absl::InvalidArgumentError("cannot fit a tree to zero rows");
  if (absl::Status s = data::ValidateWeights(data, weights); !s.ok()) return s;
  const envs::EnvSpec& spec = **envs::FindEnv(data.env_id);  // checked by Validate
  RegressionBuilder builder(data, options, weights);
  return RegressionTree(data.env_id, data.obs_dim, spec.action_box.low, spec.action_box.high,
                        builder.Build());
}

}  // namespace xrl::students
