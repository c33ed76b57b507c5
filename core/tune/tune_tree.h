// Return-tuned trees: keep a tree's structure (the imitation tree's), optimise its thresholds, and
// optionally its leaf actions and split features, for the mean undiscounted return over a fixed
// search set of episodes, not for agreement with a teacher.
//
// The search alternates three moves until the budget is spent (or the search return reaches the
// environment's ceiling, ReturnEvaluator::ReturnCeiling: 500 on CartPole-v1), keeping a candidate
// only if it scores strictly higher on the search set than the best so far:
//  1. leaf actions (tune_leaf_actions): every assignment of actions to the leaves in
//     lexicographic order when there are at most 256 (3^4 = 81 at depth 2), else every leaf in
//     node order with every other action;
//  2. split features (tune_split_features): every split in node order, every other feature, with
//     the threshold at the 1/8, 2/8, .., 7/8 quantiles of that feature over the states the best
//     tree routes through the split on the search set; a split above two leaves is tried with
//     every pair of actions for them (up to 16 pairs);
//  3. CMA-ES (cmaes.h) over the vector of all thresholds, each divided by its feature's scale: the
//     population standard deviation of the feature over the states the start tree visits on the
//     search set (1 where that is 0), so one step size fits features of any unit. A run ends on
//     flat values (tol_fun 0 over Hansen's window) or a collapsed step (tol_x 1e-4 scales); the
//     next run restarts from the best tree with a fresh seed. After a run without improvement
//     the next one doubles both the population and the step size (IPOP, with a growing step:
//     up to 32x the default population and a step of max(initial_sigma, 2) scales); after an
//     improvement both return to their start values.
// Moves 1 and 2 run first and again only after a CMA-ES run improved the tree. Every candidate's
// rollouts stop as soon as it can no longer be kept (ReturnEvaluator::MeanReturnAbove: beat the
// best tree, or for CMA-ES the generation's mu-th best so far); that changes no result, only the
// time, and a stopped candidate still counts as one evaluation of the budget.
#ifndef XRL_CORE_TUNE_TUNE_TREE_H_
#define XRL_CORE_TUNE_TUNE_TREE_H_

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "absl/status/statusor.h"
#include "core/students/tree.h"
#include "core/util/cancel_token.h"

namespace xrl::tune {

struct TuneOptions {
  // Search-set episodes, 1..100000; episode i is reset with search_seed + i. The default seeds
  // (70000 + i) are disjoint from the final evaluation's (10000 + i), collection's (20000 + k)
  // and DAgger's round selection (50000 + j) for up to 10000 episodes each.
  int search_episodes = 200;
  uint64_t search_seed = 70000;
  // Evaluations of a tree over the search set allowed, 1..10,000,000. Every rollout over the
  // search set counts (the start's, the moves', the rounding check) except the final one that
  // records the returned tree's node statistics. Never exceeded.
  int64_t budget = 3000;
  // Seeds CMA-ES (each run draws its own seed from a generator seeded with this).
  uint64_t seed = 0;
  // CMA-ES initial step size in units of each feature's scale, (0, 10].
  double initial_sigma = 0.2;
  bool tune_leaf_actions = true;
  bool tune_split_features = true;
  // 0: thresholds as found. 1..17: at the end, round every threshold to this many significant
  // decimal digits and re-evaluate once (one evaluation kept back from the budget for it); the
  // rounded tree is kept if its search return is no lower than the unrounded one's, else every
  // threshold stays as found (all or nothing: TuneResult::rounded says which).
  int round_digits = 0;
  // Thresholds per feature of the exhaustive depth-2 search that supplies a second start to
  // TuneFromBestStart (best_start.h: depth-2 MountainCar-v0 tunes only; TuneTree ignores it),
  // 0 (off) or 4..64. The search's cost grows as its tree count, ~T^4 (T = 8: 79,872 trees).
  int exhaustive_grid = 8;

  // InvalidArgumentError naming the first out-of-range field and its allowed range.
  absl::Status Validate() const;
  bool operator==(const TuneOptions&) const = default;
};

nlohmann::json ToJson(const TuneOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, TuneOptions* o);

struct TuneProgress {
  int64_t evaluations = 0;
  double best_search_return = 0.0;  // mean over the search set of the best tree so far
};

struct TuneResult {
  // Always set in a returned result. The start's structure (nodes, children, criterion) with the
  // tuned thresholds, actions and features. Its node statistics describe the tuned tree itself on
  // the search set: samples = weighted_samples = the states reaching the node, value[a] = how many
  // of those it sends to action a (one-hot at a leaf), impurity by the start's criterion. A leaf no
  // search episode reaches has samples 0 and value 1 at its action (so its action survives
  // ToJson/FromJson, which take the argmax).
  std::optional<students::DecisionTree> tree;
  double start_search_return = 0.0;
  // Invariant: search_return >= start_search_return (a candidate replaces the best only if it
  // scores strictly higher; rounding only if no lower).
  double search_return = 0.0;
  int64_t evaluations = 0;
  double wall_seconds = 0.0;
  bool rounded = false;  // round_digits > 0 and the rounded thresholds were kept
  int cmaes_runs = 0;
  int leaf_changes = 0;     // accepted leaf-action moves
  int feature_changes = 0;  // accepted split-feature moves
};

nlohmann::json ToJson(const TuneResult& r);  // the figures (not the tree)

// Tunes `start` (a tree of a registered environment) on the search set. Deterministic: the same
// start, options and machine give the same tree. `cancel` (may be null) is checked before every
// CMA-ES generation and every move's evaluation: once set, returns CancelledError. `on_progress`
// (may be null) runs on the calling thread after the start's evaluation, every accepted move and
// every CMA-ES generation. InvalidArgumentError for bad options or a malformed tree;
// InvalidArgumentError for an unknown environment too (envs::FindEnv).
absl::StatusOr<TuneResult> TuneTree(
    const students::DecisionTree& start, const TuneOptions& options,
    const util::CancelToken* cancel = nullptr,
    const std::function<void(const TuneProgress&)>& on_progress = nullptr);

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_TUNE_TREE_H_
