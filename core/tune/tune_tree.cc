#include "core/tune/tune_tree.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/random/pcg64.h"
#include "core/students/impurity.h"
#include "core/tune/cmaes.h"
#include "core/tune/return_evaluator.h"
#include "core/util/json_reader.h"

namespace xrl::tune {
namespace {

// CMA-ES settings for thresholds in units of their feature's scale (see the header).
constexpr double kTolX = 1e-4;
constexpr int kMaxDoublings = 5;  // up to 32x the default population
constexpr double kMaxRestartSigma = 2.0;
// The split-feature move tries every pair of actions for two leaves up to this many pairs.
constexpr int kMaxLeafPairs = 16;
// The leaf-action move enumerates every assignment up to this many (3^4 = 81 for depth 2).
constexpr double kMaxLeafAssignments = 256;
// Quantiles tried by the split-feature move.
constexpr int kFeatureQuantiles = 8;

double RoundSignificant(double x, int digits) {
  if (x == 0.0 || !std::isfinite(x)) return x;
  return std::strtod(absl::StrFormat("%.*g", digits, x).c_str(), nullptr);
}

// `tree` with every split threshold rounded to `digits` significant digits.
CompactTree Rounded(const CompactTree& tree, int digits) {
  CompactTree out = tree;
  for (CompactNode& n : out.nodes) {
    if (!n.is_leaf()) n.threshold = RoundSignificant(n.threshold, digits);
  }
  return out;
}

// Per-feature population standard deviation of row-major `states`; 1 where it is 0 or undefined.
std::vector<double> FeatureScales(const std::vector<float>& states, int dim) {
  const size_t rows = states.size() / dim;
  std::vector<double> scale(dim, 1.0);
  if (rows == 0) return scale;
  for (int f = 0; f < dim; ++f) {
    double sum = 0.0;
    for (size_t r = 0; r < rows; ++r) sum += states[r * dim + f];
    const double mean = sum / static_cast<double>(rows);
    double sq = 0.0;
    for (size_t r = 0; r < rows; ++r) {
      const double d = states[r * dim + f] - mean;
      sq += d * d;
    }
    const double sd = std::sqrt(sq / static_cast<double>(rows));
    if (std::isfinite(sd) && sd > 0.0) scale[f] = sd;
  }
  return scale;
}

// The start's nodes with `tree`'s decisions and statistics measured on `states` (see TuneResult).
students::DecisionTree WithStatistics(const students::DecisionTree& start, const CompactTree& tree,
                                      const std::vector<float>& states, int dim) {
  const int num_actions = start.num_actions();
  std::vector<students::TreeNode> nodes = start.nodes();
  for (size_t i = 0; i < nodes.size(); ++i) {
    students::TreeNode& n = nodes[i];
    n.feature = tree.nodes[i].feature;
    n.threshold = n.feature >= 0 ? tree.nodes[i].threshold : 0.0;
    n.samples = 0;
    n.weighted_samples = 0.0;
    n.value.assign(num_actions, 0.0);
  }
  const size_t rows = states.size() / dim;
  for (size_t r = 0; r < rows; ++r) {
    const std::span<const float> obs(states.data() + r * dim, dim);
    const int action = tree.Act(obs);
    int i = 0;
    while (true) {
      ++nodes[i].samples;
      nodes[i].value[action] += 1.0;
      const CompactNode& c = tree.nodes[i];
      if (c.feature < 0) break;
      i = static_cast<double>(obs[c.feature]) <= c.threshold ? c.left : c.right;
    }
  }
  const students::Criterion criterion =
      students::ParseCriterion(start.criterion()).value_or(students::Criterion::kGini);
  for (size_t i = 0; i < nodes.size(); ++i) {
    students::TreeNode& n = nodes[i];
    n.weighted_samples = n.samples;
    n.impurity = n.samples > 0 ? students::Impurity(criterion, n.value, n.weighted_samples) : 0.0;
    if (n.is_leaf()) {
      n.action = tree.nodes[i].action;
      // Invariant: argmax(value) == action, so the action survives a save and load.
      if (n.samples == 0) n.value[n.action] = 1.0;
    } else {
      n.action =
          static_cast<int>(std::max_element(n.value.begin(), n.value.end()) - n.value.begin());
    }
  }
  return students::DecisionTree(start.env_id(), start.obs_dim(), num_actions, std::move(nodes),
                                start.criterion());
}

// The search state shared by the moves: the best tree so far and the evaluation budget.
class Search {
 public:
  Search(ReturnEvaluator* evaluator, int64_t limit, const util::CancelToken* cancel,
         const std::function<void(const TuneProgress&)>* on_progress)
      : evaluator_(evaluator), limit_(limit), cancel_(cancel), on_progress_(on_progress) {}

  bool budget_left() const { return evaluations_ < limit_; }
  int64_t evaluations() const { return evaluations_; }
  int64_t limit() const { return limit_; }
  bool cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }
  const CompactTree& best() const { return best_; }
  double best_return() const { return best_return_; }

  // Evaluates one candidate (precondition: budget_left()).
  double Evaluate(const CompactTree& tree, std::vector<float>* visited = nullptr) {
    ++evaluations_;
    return evaluator_->MeanReturn(tree, visited);
  }

  // Evaluates one candidate exactly when its mean return is at least `floor`, else returns some
  // value below `floor` (ReturnEvaluator::MeanReturnAbove). Precondition: budget_left().
  double EvaluateAbove(const CompactTree& tree, double floor) {
    ++evaluations_;
    return evaluator_->MeanReturnAbove(tree, floor);
  }

  void SetBest(const CompactTree& tree, double value) {
    best_ = tree;
    best_return_ = value;
    Report(value);
  }

  // Evaluates `candidate` if the budget allows; it becomes the best if strictly better.
  bool Offer(const CompactTree& candidate) {
    if (!budget_left() || cancelled()) return false;
    const double value = EvaluateAbove(candidate, best_return_);
    if (!(value > best_return_)) return false;
    best_ = candidate;
    best_return_ = value;
    Report(value);
    return true;
  }

  void Report(double best_seen) const {
    if (*on_progress_) (*on_progress_)({evaluations_, std::max(best_return_, best_seen)});
  }

 private:
  ReturnEvaluator* evaluator_;
  int64_t limit_;
  const util::CancelToken* cancel_;
  const std::function<void(const TuneProgress&)>* on_progress_;
  int64_t evaluations_ = 0;
  CompactTree best_;
  double best_return_ = 0.0;
};

// Every assignment of actions to the leaves when there are at most kMaxLeafAssignments, in
// lexicographic order (leaves in node order); else one leaf at a time.
int LeafMove(Search& search, int num_actions) {
  const std::vector<int> leaves = search.best().Leaves();
  double assignments = std::pow(num_actions, static_cast<double>(leaves.size()));
  int changes = 0;
  if (assignments <= kMaxLeafAssignments) {
    std::vector<int> digits(leaves.size(), 0);
    for (int k = 0; k < static_cast<int>(assignments); ++k) {
      for (int i = static_cast<int>(leaves.size()) - 1, v = k; i >= 0; --i, v /= num_actions) {
        digits[i] = v % num_actions;
      }
      CompactTree candidate = search.best();
      bool same = true;
      for (size_t i = 0; i < leaves.size(); ++i) {
        same = same && candidate.nodes[leaves[i]].action == digits[i];
        candidate.nodes[leaves[i]].action = digits[i];
      }
      if (!same && search.Offer(candidate)) ++changes;
    }
    return changes;
  }
  for (int leaf : leaves) {
    for (int a = 0; a < num_actions; ++a) {
      if (a == search.best().nodes[leaf].action) continue;
      CompactTree candidate = search.best();
      candidate.nodes[leaf].action = a;
      if (search.Offer(candidate)) ++changes;
    }
  }
  return changes;
}

int FeatureMove(Search& search, int dim, int num_actions) {
  if (!search.budget_left() || search.cancelled()) return 0;
  std::vector<float> states;
  const CompactTree routed = search.best();  // the quantiles are those of this tree's routing
  search.Evaluate(routed, &states);
  const size_t rows = states.size() / dim;
  int changes = 0;
  for (int s : routed.Splits()) {
    std::vector<size_t> reaching;
    for (size_t r = 0; r < rows; ++r) {
      const std::span<const float> obs(states.data() + r * dim, dim);
      int i = 0;
      while (i != s && routed.nodes[i].feature >= 0) {
        const CompactNode& c = routed.nodes[i];
        i = static_cast<double>(obs[c.feature]) <= c.threshold ? c.left : c.right;
      }
      if (i == s) reaching.push_back(r);
    }
    if (reaching.empty()) continue;
    for (int f = 0; f < dim; ++f) {
      if (f == search.best().nodes[s].feature) continue;
      std::vector<float> values;
      values.reserve(reaching.size());
      for (size_t r : reaching) values.push_back(states[r * dim + f]);
      std::sort(values.begin(), values.end());
      double previous = std::nan("");
      for (int q = 1; q < kFeatureQuantiles; ++q) {
        const double t = values[(values.size() - 1) * q / kFeatureQuantiles];
        if (t == previous) continue;
        previous = t;
        CompactTree candidate = search.best();
        candidate.nodes[s].feature = f;
        candidate.nodes[s].threshold = t;
        const int left = candidate.nodes[s].left, right = candidate.nodes[s].right;
        // Above two leaves, the new split is tried with every pair of leaf actions.
        if (!candidate.nodes[left].is_leaf() || !candidate.nodes[right].is_leaf() ||
            num_actions * num_actions > kMaxLeafPairs) {
          if (search.Offer(candidate)) ++changes;
          continue;
        }
        for (int a = 0; a < num_actions; ++a) {
          for (int b = 0; b < num_actions; ++b) {
            candidate.nodes[left].action = a;
            candidate.nodes[right].action = b;
            if (search.Offer(candidate)) ++changes;
          }
        }
      }
    }
  }
  return changes;
}

// One CMA-ES run over the thresholds of `splits` from the best tree, in units of `scale`; the
// run's best point replaces the best tree if it is strictly better. Returns whether it did.
absl::StatusOr<bool> CmaesMove(Search& search, const std::vector<int>& splits,
                               const std::vector<double>& scale, double initial_sigma,
                               int doublings, uint64_t seed, double ceiling,
                               const util::CancelToken* cancel) {
  CompactTree candidate = search.best();
  Eigen::VectorXd x0(splits.size());
  for (size_t k = 0; k < splits.size(); ++k) {
    const CompactNode& n = candidate.nodes[splits[k]];
    x0[k] = n.threshold / scale[n.feature];
  }
  CmaesOptions cma;
  cma.population = DefaultCmaesParameters(static_cast<int>(splits.size())).lambda << doublings;
  cma.initial_sigma =
      std::max(initial_sigma, std::min(initial_sigma * (1 << doublings), kMaxRestartSigma));
  cma.target = -ceiling;
  cma.max_evaluations = search.limit() - search.evaluations();
  cma.tol_x = kTolX;
  cma.tol_fun = 0.0;
  cma.seed = seed;
  const auto set_thresholds = [&](const Eigen::VectorXd& x) {
    for (size_t k = 0; k < splits.size(); ++k) {
      CompactNode& n = candidate.nodes[splits[k]];
      n.threshold = x[k] * scale[n.feature];
    }
  };
  // A point CMA-ES cannot select (worse than the generation's mu-th best so far) is dropped as
  // soon as its rollouts show it: the run is the exact objective's (cmaes.h).
  const CmaesCutoffObjective objective = [&](const Eigen::VectorXd& x, double cutoff) {
    set_thresholds(x);
    return -search.EvaluateAbove(candidate, -cutoff);
  };
  absl::StatusOr<CmaesResult> run = MinimizeCmaes(
      objective, x0, cma, cancel, [&](const CmaesProgress& p) { search.Report(-p.best_value); });
  if (!run.ok()) return run.status();
  // Only a strict improvement: the invariant search_return >= start_search_return.
  if (!(-run->best_value > search.best_return())) return false;
  set_thresholds(run->best_x);  // the same arithmetic as when it was evaluated
  search.SetBest(candidate, -run->best_value);
  return true;
}

}  // namespace

absl::Status TuneOptions::Validate() const {
  if (search_episodes < 1 || search_episodes > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("search_episodes = ", search_episodes, " is out of range: allowed 1..100000"));
  }
  if (budget < 1 || budget > 10000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("budget = ", budget, " is out of range: allowed 1..10000000"));
  }
  if (!(initial_sigma > 0.0 && initial_sigma <= 10.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_sigma = ", initial_sigma, " is out of range: allowed (0, 10]"));
  }
  if (round_digits < 0 || round_digits > 17) {
    return absl::InvalidArgumentError(absl::StrCat(
        "round_digits = ", round_digits, " is out of range: allowed 0 (no rounding) or 1..17"));
  }
  if (exhaustive_grid != 0 && (exhaustive_grid < 4 || exhaustive_grid > 64)) {
    return absl::InvalidArgumentError(absl::StrCat("exhaustive_grid = ", exhaustive_grid,
                                                   " is out of range: allowed 0 (off) or 4..64"));
  }
  return absl::OkStatus();
}

nlohmann::json ToJson(const TuneOptions& o) {
  return {{"search_episodes", o.search_episodes},
          {"search_seed", o.search_seed},
          {"budget", o.budget},
          {"seed", o.seed},
          {"initial_sigma", o.initial_sigma},
          {"tune_leaf_actions", o.tune_leaf_actions},
          {"tune_split_features", o.tune_split_features},
          {"round_digits", o.round_digits},
          {"exhaustive_grid", o.exhaustive_grid}};
}

absl::Status ApplyJson(const nlohmann::json& j, TuneOptions* o) {
  TuneOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("search_episodes", &read.search_episodes);
  r.ReadOptional("search_seed", &read.search_seed);
  r.ReadOptional("budget", &read.budget);
  r.ReadOptional("seed", &read.seed);
  r.ReadOptional("initial_sigma", &read.initial_sigma);
  r.ReadOptional("tune_leaf_actions", &read.tune_leaf_actions);
  r.ReadOptional("tune_split_features", &read.tune_split_features);
  r.ReadOptional("round_digits", &read.round_digits);
  r.ReadOptional("exhaustive_grid", &read.exhaustive_grid);
  r.RejectUnknownKeys();
  if (r.ok()) *o = read;
  return r.status();
}

nlohmann::json ToJson(const TuneResult& r) {
  return {{"start_search_return", r.start_search_return},
          {"search_return", r.search_return},
          {"evaluations", r.evaluations},
          {"wall_seconds", r.wall_seconds},
          {"rounded", r.rounded},
          {"cmaes_runs", r.cmaes_runs},
          {"leaf_changes", r.leaf_changes},
          {"feature_changes", r.feature_changes}};
}

absl::StatusOr<TuneResult> TuneTree(const students::DecisionTree& start, const TuneOptions& options,
                                    const util::CancelToken* cancel,
                                    const std::function<void(const TuneProgress&)>& on_progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<ReturnEvaluator> made =
      ReturnEvaluator::Create(start.env_id(), options.search_episodes, options.search_seed);
  if (!made.ok()) return made.status();
  ReturnEvaluator& evaluator = *made;
  const int dim = evaluator.obs_dim();
  if (start.obs_dim() != dim || start.num_actions() != evaluator.num_actions()) {
    return absl::InvalidArgumentError("the tree's dimensions do not match its environment");
  }
  const CompactTree start_tree = CompactTree::From(start);
  if (absl::Status s = evaluator.Check(start_tree); !s.ok()) return s;
  if (cancel != nullptr && cancel->cancelled()) return absl::CancelledError("tuning cancelled");

  const bool rounding = options.round_digits > 0;
  // One evaluation is kept back for the rounding check when the budget has room for it.
  const int64_t limit = rounding && options.budget > 1 ? options.budget - 1 : options.budget;
  Search search(&evaluator, limit, cancel, &on_progress);
  std::vector<float> start_states;
  search.SetBest(start_tree, search.Evaluate(start_tree, &start_states));
  const std::vector<double> scale = FeatureScales(start_states, dim);

  TuneResult result;
  result.start_search_return = search.best_return();
  random::Pcg64 seeds(options.seed);
  const std::vector<int> splits = start_tree.Splits();  // the moves never add or remove splits
  const double ceiling = evaluator.ReturnCeiling();
  int doublings = 0;
  bool moves_due = true;
  while (search.budget_left() && search.best_return() < ceiling) {
    if (search.cancelled()) return absl::CancelledError("tuning cancelled");
    if (moves_due) {
      moves_due = false;
      if (options.tune_leaf_actions)
        result.leaf_changes += LeafMove(search, evaluator.num_actions());
      if (options.tune_split_features)
        result.feature_changes += FeatureMove(search, dim, evaluator.num_actions());
      if (search.cancelled()) return absl::CancelledError("tuning cancelled");
    }
    if (splits.empty() || !search.budget_left() || search.best_return() >= ceiling) break;

    absl::StatusOr<bool> improved = CmaesMove(search, splits, scale, options.initial_sigma,
                                              doublings, seeds.NextUint64(), ceiling, cancel);
    if (!improved.ok()) return improved.status();
    ++result.cmaes_runs;
    if (*improved) {
      moves_due = true;
      doublings = 0;
    } else {
      doublings = std::min(doublings + 1, kMaxDoublings);
    }
  }

  CompactTree final_tree = search.best();
  double final_return = search.best_return();
  int64_t evaluations = search.evaluations();
  if (rounding && evaluations < options.budget) {
    const CompactTree rounded = Rounded(final_tree, options.round_digits);
    if (rounded == final_tree) {
      result.rounded = true;
    } else {
      ++evaluations;
      const double value = evaluator.MeanReturn(rounded);
      if (value >= final_return) {
        final_tree = rounded;
        final_return = value;
        result.rounded = true;
      }
    }
  }
  std::vector<float> final_states;
  evaluator.MeanReturn(final_tree, &final_states);  // statistics only: not counted
  result.tree = WithStatistics(start, final_tree, final_states, dim);
  result.search_return = final_return;
  result.evaluations = evaluations;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace xrl::tune
