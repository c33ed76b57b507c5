#include "core/students/oblique_tree.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/students/cart.h"
#include "core/students/impurity.h"
#include "core/students/oblique_rounding.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

// scikit-learn's FEATURE_THRESHOLD (float32): values closer than this count as equal.
constexpr float kFeatureThreshold = 1e-7f;
// Projections closer than this (relative to max(1, |z|)) count as equal.
constexpr double kProjectionTolerance = 1e-12;
// Coordinate-search steps on a standardised unit direction.
constexpr double kRefineSteps[] = {0.4, 0.2, 0.1, 0.05, 0.025};

// A candidate split: `features` (ascending) and raw-unit `weights` (empty: axis-aligned on
// features[0]), the threshold and the children's weighted impurity `cost`.
struct Candidate {
  std::vector<int> features;
  std::vector<double> weights;
  double threshold = 0.0;
  double cost = std::numeric_limits<double>::infinity();
  bool valid() const { return std::isfinite(cost); }
};

// A uniform draw from [0, n) off a splitmix64 stream (portable, unlike std::shuffle).
uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Every set of 2..k features of d, by size, lexicographic within a size; with a non-zero seed
// each size's sets are shuffled (Fisher-Yates off SplitMix).
std::vector<std::vector<int>> FeatureSets(int d, int k, uint64_t seed) {
  std::vector<std::vector<int>> out;
  uint64_t state = seed;
  for (int size = 2; size <= std::min(k, d); ++size) {
    std::vector<std::vector<int>> sets;
    std::vector<int> s(size);
    for (int i = 0; i < size; ++i) s[i] = i;
    while (true) {
      sets.push_back(s);
      int i = size - 1;
      while (i >= 0 && s[i] == d - size + i) --i;
      if (i < 0) break;
      ++s[i];
      for (int j = i + 1; j < size; ++j) s[j] = s[j - 1] + 1;
    }
    if (seed != 0) {
      for (size_t i = sets.size(); i > 1; --i) {
        std::swap(sets[i - 1], sets[SplitMix(&state) % i]);
      }
    }
    out.insert(out.end(), sets.begin(), sets.end());
  }
  return out;
}

// What differs between the kinds: per row, the statistics a node sums (classification: the
// weight on the row's class, kStats = classes; regression: w y_j and w y_j^2 per component), and
// the weighted impurity (impurity times weight) of summed statistics.
template <typename Space>
struct Targets;

template <>
struct Targets<rl::Discrete> {
  Targets(const data::Dataset& d, Criterion c) : data(d), criterion(c), stats(d.num_actions) {}
  void Add(int row, double w, double* s) const { s[data.actions[row]] += w; }
  double Cost(const double* s, double total) const {
    if (criterion == Criterion::kGini) {
      double sq = 0.0;
      for (int c = 0; c < stats; ++c) sq += s[c] * s[c];
      return total - sq / total;
    }
    double h = 0.0;
    for (int c = 0; c < stats; ++c) {
      if (s[c] > 0.0) h -= s[c] * std::log2(s[c] / total);
    }
    return h;
  }
  // Weighted class counts; the action is their argmax, ties to the lowest class.
  void Fill(const double* s, double total, TreeNode* n) const {
    n->value.assign(s, s + stats);
    n->impurity = total > 0.0 ? Impurity(criterion, n->value, total) : 0.0;
    n->action =
        static_cast<int>(std::max_element(n->value.begin(), n->value.end()) - n->value.begin());
  }
  const data::Dataset& data;
  Criterion criterion;
  int stats;
};

template <>
struct Targets<rl::Box> {
  Targets(const data::ContinuousDataset& d, Criterion /*squared_error*/)
      : data(d), outputs(d.action_dim), stats(2 * d.action_dim) {}
  void Add(int row, double w, double* s) const {
    const std::span<const float> y = data.action(row);
    for (int j = 0; j < outputs; ++j) {
      s[j] += w * y[j];
      s[outputs + j] += w * y[j] * static_cast<double>(y[j]);
    }
  }
  // Weight times the mean over components of the squared error around the mean.
  double Cost(const double* s, double total) const {
    double c = 0.0;
    for (int j = 0; j < outputs; ++j) c += s[outputs + j] - s[j] * s[j] / total;
    return std::max(c / outputs, 0.0);
  }
  void Fill(const double* s, double total, TreeNode* n) const {
    n->value.resize(outputs);
    for (int j = 0; j < outputs; ++j) n->value[j] = total > 0.0 ? s[j] / total : 0.0;
    n->impurity = total > 0.0 ? Cost(s, total) / total : 0.0;
  }
  const data::ContinuousDataset& data;
  int outputs;
  int stats;
};

template <typename Space>
class ObliqueGrower {
 public:
  ObliqueGrower(const data::DatasetOf<Space>& data, const ObliqueOptions& options,
                std::span<const double> weights, const util::CancelToken* cancel)
      : data_(data),
        options_(options),
        targets_(data, *ParseCriterion(options.criterion)),
        weights_(weights),
        cancel_(cancel),
        sets_(FeatureSets(data.obs_dim, options.max_split_features,
                          static_cast<uint64_t>(options.seed))),
        rows_(data.size()) {
    for (int i = 0; i < data.size(); ++i) rows_[i] = i;
  }

  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }

  std::vector<TreeNode> Grow() {
    Grow(0, static_cast<int>(rows_.size()), 0);
    return std::move(nodes_);
  }

 private:
  double Weight(int row) const { return weights_.empty() ? 1.0 : weights_[row]; }

  // Adds the node of rows_[begin, end) and, recursively, its subtree; returns its index.
  int Grow(int begin, int end, int depth) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    std::vector<double> total(targets_.stats, 0.0);
    double weight = 0.0;
    for (int p = begin; p < end; ++p) {
      const double w = Weight(rows_[p]);
      targets_.Add(rows_[p], w, total.data());
      weight += w;
    }
    {
      TreeNode& n = nodes_[index];
      n.samples = end - begin;
      n.weighted_samples = weight;
      targets_.Fill(total.data(), weight, &n);
    }
    const TreeNode& n = nodes_[index];
    if (depth >= options_.max_depth || n.samples < 2 * options_.min_samples_leaf ||
        n.impurity <= DBL_EPSILON || !(weight > 0.0) || Cancelled()) {
      return index;
    }
    const double node_cost = targets_.Cost(total.data(), weight);
    const Candidate best = BestSplit(begin, end, total, weight);
    if (Cancelled() || !best.valid() || !(best.cost < node_cost - 1e-12 * weight)) return index;
    TreeNode& split = nodes_[index];
    split.feature = best.features[0];
    split.threshold = best.threshold;
    if (!best.weights.empty()) {
      split.split_features = best.features;
      split.split_weights = best.weights;
    }
    // Left rows first, each side in its previous order.
    const TreeNode test = split;
    const auto mid = std::stable_partition(rows_.begin() + begin, rows_.begin() + end,
                                           [&](int r) { return GoesLeft(test, data_.row(r)); });
    const int m = static_cast<int>(mid - rows_.begin());
    const int left = Grow(begin, m, depth + 1);
    const int right = Grow(m, end, depth + 1);
    nodes_[index].left = left;
    nodes_[index].right = right;
    return index;
  }

  // The lowest-cost split of rows_[begin, end): single features, then each feature set's
  // directions, then the best oblique candidate refined. The first strictly better one wins.
  Candidate BestSplit(int begin, int end, const std::vector<double>& total, double weight) {
    Candidate best;
    for (int f = 0; f < data_.obs_dim && !Cancelled(); ++f) {
      Candidate c;
      c.features = {f};
      Scan(begin, end, total, weight, &c);
      if (c.cost < best.cost) best = c;
    }
    Candidate oblique;
    for (const std::vector<int>& set : sets_) {
      if (Cancelled()) return best;
      Standardised z;
      if (!Standardise(set, begin, end, &z)) continue;
      for (Eigen::VectorXd u : Directions(z)) {
        Candidate c = FromStandardised(set, z, u);
        if (c.weights.empty()) continue;
        Scan(begin, end, total, weight, &c);
        if (c.cost < oblique.cost) {
          oblique = c;
          oblique_set_ = set;
          oblique_z_ = z;
          oblique_u_ = u.normalized();
        }
      }
    }
    if (oblique.valid()) Refine(begin, end, total, weight, &oblique);
    if (oblique.cost < best.cost) best = oblique;
    return best;
  }

  // A feature set's standardisation on the node's rows and the weighted moments of the
  // standardised values, overall and per class / the targets' components.
  struct Standardised {
    Eigen::VectorXd mean, scale;
    // Classification: per class, weight, sum of z, sum of z z^T. Regression: one "class".
    std::vector<double> w;
    std::vector<Eigen::VectorXd> sum;
    std::vector<Eigen::MatrixXd> outer;
    // Regression: per component, sum of w (y_j - mean_j) z.
    std::vector<Eigen::VectorXd> zy;
  };

  // False when a feature of `set` is constant on the rows (so the set adds no direction).
  bool Standardise(const std::vector<int>& set, int begin, int end, Standardised* z) const {
    const int s = static_cast<int>(set.size());
    z->mean = Eigen::VectorXd::Zero(s);
    z->scale = Eigen::VectorXd::Zero(s);
    double weight = 0.0;
    for (int p = begin; p < end; ++p) {
      const int r = rows_[p];
      const double w = Weight(r);
      weight += w;
      for (int i = 0; i < s; ++i) z->mean[i] += w * data_.row(r)[set[i]];
    }
    z->mean /= weight;
    for (int p = begin; p < end; ++p) {
      const int r = rows_[p];
      const double w = Weight(r);
      for (int i = 0; i < s; ++i) {
        const double c = data_.row(r)[set[i]] - z->mean[i];
        z->scale[i] += w * c * c;
      }
    }
    for (int i = 0; i < s; ++i) {
      z->scale[i] = std::sqrt(z->scale[i] / weight);
      if (!(z->scale[i] > 1e-12 * std::max(1.0, std::abs(z->mean[i])))) return false;
    }
    const int groups = Space::kContinuous ? 1 : targets_.stats;
    z->w.assign(groups, 0.0);
    z->sum.assign(groups, Eigen::VectorXd::Zero(s));
    z->outer.assign(groups, Eigen::MatrixXd::Zero(s, s));
    Eigen::VectorXd x(s);
    std::vector<double> ymean;
    if constexpr (Space::kContinuous) {
      ymean.assign(targets_.outputs, 0.0);
      for (int p = begin; p < end; ++p) {
        const int r = rows_[p];
        for (int j = 0; j < targets_.outputs; ++j) ymean[j] += Weight(r) * data_.action(r)[j];
      }
      for (double& m : ymean) m /= weight;
      z->zy.assign(targets_.outputs, Eigen::VectorXd::Zero(s));
    }
    for (int p = begin; p < end; ++p) {
      const int r = rows_[p];
      const double w = Weight(r);
      for (int i = 0; i < s; ++i) x[i] = (data_.row(r)[set[i]] - z->mean[i]) / z->scale[i];
      int g = 0;
      if constexpr (!Space::kContinuous) {
        g = data_.actions[r];
      } else {
        for (int j = 0; j < targets_.outputs; ++j) {
          z->zy[j] += (w * (data_.action(r)[j] - ymean[j])) * x;
        }
      }
      z->w[g] += w;
      z->sum[g] += w * x;
      z->outer[g] += w * x * x.transpose();
    }
    return true;
  }

  // Candidate directions in standardised units: Fisher discriminants of each class against the
  // rest (classification), least-squares directions of each component (regression).
  std::vector<Eigen::VectorXd> Directions(const Standardised& z) const {
    const int s = static_cast<int>(z.mean.size());
    std::vector<Eigen::VectorXd> out;
    const Eigen::MatrixXd ridge = 1e-6 * Eigen::MatrixXd::Identity(s, s);
    if constexpr (Space::kContinuous) {
      const Eigen::MatrixXd cov = z.outer[0] / z.w[0] + ridge;
      const Eigen::LDLT<Eigen::MatrixXd> solve(cov);
      for (const Eigen::VectorXd& zy : z.zy) out.push_back(solve.solve(zy / z.w[0]));
    } else {
      double all_w = 0.0;
      Eigen::VectorXd all_sum = Eigen::VectorXd::Zero(s);
      Eigen::MatrixXd all_outer = Eigen::MatrixXd::Zero(s, s);
      for (size_t g = 0; g < z.w.size(); ++g) {
        all_w += z.w[g];
        all_sum += z.sum[g];
        all_outer += z.outer[g];
      }
      const int classes = static_cast<int>(z.w.size());
      for (int c = classes == 2 ? 1 : 0; c < classes; ++c) {
        const double wc = z.w[c];
        const double wr = all_w - wc;
        if (!(wc > 0.0) || !(wr > 0.0)) continue;
        const Eigen::VectorXd mc = z.sum[c] / wc;
        const Eigen::VectorXd mr = (all_sum - z.sum[c]) / wr;
        // Pooled within-group scatter, per unit weight.
        const Eigen::MatrixXd sc = z.outer[c] - wc * mc * mc.transpose();
        const Eigen::MatrixXd sr = (all_outer - z.outer[c]) - wr * mr * mr.transpose();
        const Eigen::MatrixXd within = (sc + sr) / all_w + ridge;
        out.push_back(within.ldlt().solve(mc - mr));
      }
    }
    return out;
  }

  // The raw-unit split of standardised direction u: w_i = u_i / scale_i, scaled so the largest
  // |w_i| is +1. No weights when u is not finite or zero.
  static Candidate FromStandardised(const std::vector<int>& set, const Standardised& z,
                                    const Eigen::VectorXd& u) {
    Candidate c;
    c.features = set;
    std::vector<double> w(set.size());
    int largest = 0;
    for (size_t i = 0; i < set.size(); ++i) {
      w[i] = u[i] / z.scale[i];
      if (!std::isfinite(w[i])) return c;
      if (std::abs(w[i]) > std::abs(w[largest])) largest = static_cast<int>(i);
    }
    if (!(std::abs(w[largest]) > 0.0)) return c;
    const double pivot = w[largest];
    for (double& v : w) v /= pivot;
    w[largest] = 1.0;
    c.weights = std::move(w);
    return c;
  }

  // The coordinate search of BestSplit on the best oblique candidate's standardised direction.
  void Refine(int begin, int end, const std::vector<double>& total, double weight,
              Candidate* best) {
    Eigen::VectorXd u = oblique_u_;
    for (double step : kRefineSteps) {
      for (int i = 0; i < u.size(); ++i) {
        for (double sign : {1.0, -1.0}) {
          if (Cancelled()) return;
          Eigen::VectorXd v = u;
          v[i] += sign * step;
          if (!(v.norm() > 0.0)) continue;
          v.normalize();
          Candidate c = FromStandardised(oblique_set_, oblique_z_, v);
          if (c.weights.empty()) continue;
          Scan(begin, end, total, weight, &c);
          if (c.cost < best->cost) {
            *best = std::move(c);
            u = v;
            break;
          }
        }
      }
    }
  }

  // The best threshold of candidate c's projection over rows_[begin, end), as CART scans a
  // feature: sets c->threshold and c->cost (infinite when no threshold is allowed).
  void Scan(int begin, int end, const std::vector<double>& total, double weight, Candidate* c) {
    const int n = end - begin;
    TreeNode test;
    test.feature = c->features[0];
    if (!c->weights.empty()) {
      test.split_features = c->features;
      test.split_weights = c->weights;
    }
    const bool axis = c->weights.empty();
    order_.resize(n);
    for (int p = 0; p < n; ++p) {
      const int r = rows_[begin + p];
      order_[p] = {SplitValue(test, data_.row(r)), r};
    }
    std::sort(order_.begin(), order_.end());
    const double lo = order_.front().first, hi = order_.back().first;
    if (axis ? !(static_cast<float>(hi) > static_cast<float>(lo) + kFeatureThreshold)
             : !(hi > lo + kProjectionTolerance * std::max(1.0, std::abs(lo)))) {
      return;  // constant
    }
    left_.assign(targets_.stats, 0.0);
    right_.resize(targets_.stats);
    double w_left = 0.0;
    const int min_leaf = options_.min_samples_leaf;
    for (int i = 0; i + 1 < n; ++i) {
      const double w = Weight(order_[i].second);
      targets_.Add(order_[i].second, w, left_.data());
      w_left += w;
      if (i + 1 < min_leaf || n - i - 1 < min_leaf) continue;
      const double x = order_[i].first, next = order_[i + 1].first;
      const bool distinct =
          axis ? static_cast<float>(next) > static_cast<float>(x) + kFeatureThreshold
               : next > x + kProjectionTolerance * std::max(1.0, std::abs(x));
      const double w_right = weight - w_left;
      if (!distinct || !(w_left > 0.0) || !(w_right > 0.0)) continue;
      for (int k = 0; k < targets_.stats; ++k) right_[k] = total[k] - left_[k];
      const double cost =
          targets_.Cost(left_.data(), w_left) + targets_.Cost(right_.data(), w_right);
      if (cost < c->cost) {
        c->cost = cost;
        // Halfway, or x when the midpoint rounds to next (CART's rule).
        double t = x / 2.0 + next / 2.0;
        if (t == next || std::isinf(t)) t = x;
        c->threshold = t;
      }
    }
  }

  const data::DatasetOf<Space>& data_;
  const ObliqueOptions& options_;
  const Targets<Space> targets_;
  std::span<const double> weights_;
  const util::CancelToken* cancel_;
  const std::vector<std::vector<int>> sets_;
  // Invariant: each node's rows are a contiguous range of rows_, its left child's first.
  std::vector<int> rows_;
  std::vector<TreeNode> nodes_;
  // Scratch of Scan and of BestSplit's refinement.
  std::vector<std::pair<double, int>> order_;
  std::vector<double> left_, right_;
  std::vector<int> oblique_set_;
  Standardised oblique_z_;
  Eigen::VectorXd oblique_u_;
};

CartOptions CartOptionsOf(const ObliqueOptions& o) {
  CartOptions c;
  c.max_depth = o.max_depth;
  c.min_samples_leaf = o.min_samples_leaf;
  c.criterion = o.criterion;
  c.random_state = o.seed;
  return c;
}

}  // namespace

absl::Status ObliqueOptions::Validate() const {
  if (max_depth < 1 || max_depth > 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_depth = ", max_depth, " is out of range: allowed 1..8"));
  }
  if (max_split_features < 1 || max_split_features > 4) {
    return absl::InvalidArgumentError(absl::StrCat("max_split_features = ", max_split_features,
                                                   " is out of range: allowed 1..4"));
  }
  if (min_samples_leaf < 1 || min_samples_leaf > 1000000000) {
    return absl::InvalidArgumentError(absl::StrCat("min_samples_leaf = ", min_samples_leaf,
                                                   " is out of range: allowed 1..1000000000"));
  }
  if (seed < 0 || seed > 4294967295LL) {
    return absl::InvalidArgumentError(
        absl::StrCat("seed = ", seed, " is out of range: allowed 0..4294967295"));
  }
  return ParseCriterion(criterion).status();
}

template <rl::ActionSpace Space>
absl::Status ObliqueOptions::ValidateFor() const {
  if (absl::Status s = Validate(); !s.ok()) return s;
  const bool regression = *ParseCriterion(criterion) == Criterion::kSquaredError;
  if (regression != Space::kContinuous) {
    return absl::InvalidArgumentError(absl::StrCat(
        "criterion = '", criterion, "' is for ",
        regression ? "regression trees; a discrete-action dataset takes gini or entropy"
                   : "classification trees; a continuous-action dataset takes squared_error"));
  }
  return absl::OkStatus();
}

template absl::Status ObliqueOptions::ValidateFor<rl::Discrete>() const;
template absl::Status ObliqueOptions::ValidateFor<rl::Box>() const;

ObliqueOptions RegressionObliqueDefaults() {
  ObliqueOptions o;
  o.criterion = "squared_error";
  return o;
}

nlohmann::json ToJson(const ObliqueOptions& o) {
  return {{"max_depth", o.max_depth},
          {"max_split_features", o.max_split_features},
          {"min_samples_leaf", o.min_samples_leaf},
          {"criterion", o.criterion},
          {"seed", o.seed},
          {"round_splits", o.round_splits}};
}

absl::Status ApplyJson(const nlohmann::json& j, ObliqueOptions* o) {
  ObliqueOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("max_depth", &read.max_depth);
  r.ReadOptional("max_split_features", &read.max_split_features);
  r.ReadOptional("min_samples_leaf", &read.min_samples_leaf);
  r.ReadOptional("criterion", &read.criterion);
  r.ReadOptional("seed", &read.seed);
  r.ReadOptional("round_splits", &read.round_splits);
  r.RejectUnknownKeys();
  if (r.ok()) *o = std::move(read);
  return r.status();
}

template <rl::ActionSpace Space>
absl::StatusOr<Tree<Space>> FitObliqueTree(const data::DatasetOf<Space>& data,
                                           const ObliqueOptions& options,
                                           std::span<const double> weights,
                                           const util::CancelToken* cancel) {
  if (absl::Status s = options.ValidateFor<Space>(); !s.ok()) return s;
  if (options.max_split_features == 1)
    return FitCart(data, CartOptionsOf(options), weights, cancel);
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  if (data.size() == 0) return absl::InvalidArgumentError("cannot fit a tree to zero rows");
  if (absl::Status s = data::ValidateWeights(data, weights); !s.ok()) return s;
  ObliqueGrower<Space> grower(data, options, weights, cancel);
  std::vector<TreeNode> nodes = grower.Grow();
  if (grower.Cancelled()) return absl::CancelledError("cancelled while fitting the tree");
  std::optional<Tree<Space>> tree;
  if constexpr (Space::kContinuous) {
    const envs::EnvSpec& spec = **envs::FindEnv(data.env_id);  // checked by Validate
    tree.emplace(data.env_id, data.obs_dim, spec.action_box.low, spec.action_box.high,
                 std::move(nodes));
  } else {
    tree.emplace(data.env_id, data.obs_dim, data.num_actions, std::move(nodes), options.criterion);
  }
  if (!options.round_splits) return *std::move(tree);
  return std::move(RoundObliqueSplits(*tree, data.obs).tree);
}

template absl::StatusOr<Tree<rl::Discrete>> FitObliqueTree(const data::DatasetOf<rl::Discrete>&,
                                                           const ObliqueOptions&,
                                                           std::span<const double>,
                                                           const util::CancelToken*);
template absl::StatusOr<Tree<rl::Box>> FitObliqueTree(const data::DatasetOf<rl::Box>&,
                                                      const ObliqueOptions&,
                                                      std::span<const double>,
                                                      const util::CancelToken*);

}  // namespace xrl::students
