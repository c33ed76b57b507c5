// A measured limit: the best depth-2 tree on a threshold grid, found by enumerating them all.
//
// Enumerated trees (T = grid_size thresholds per feature, d features, A actions): every root
// (feature, threshold); below it, each child either a leaf (any action) or a split on any feature
// and grid threshold whose two leaves take different actions. Reductions that lose nothing:
//  * a child split on the root's feature only at thresholds that split the child's side (left:
//    below the root's threshold, right: above it); elsewhere it is a leaf, enumerated as such;
//  * a child split with equal leaf actions is the leaf with that action, enumerated as such;
//  * the A constant trees are skipped (depth 0).
// For MountainCar-v0 (d = 2, A = 3) that is 79,872 trees for T = 8, 638,976 for T = 16 and
// 2,156,544 for T = 24 (sum over roots of (3 + 6 (T + i)) (3 + 6 (2T - 1 - i)) - 3, i < T).
// Leaf actions of one tree shape are the innermost loop. Two exact savings keep the count cheap:
//  * duplicates: a tree that takes the same action as an already evaluated tree of the same
//    shape and thresholds on every leaf that tree reached makes the same decisions on every
//    state and so has the same search return (or is pruned at the same point): not simulated;
//  * bounds: an evaluation stops once the return so far plus an upper bound on the rest cannot
//    beat the keep-th best found so far. The bound on the rest is proven per environment:
//    MountainCar-v0 gives -1 per step until the end, which is at least the larger of
//    ceil((0.5 - p) / 0.07) steps away (the position moves at most kMaxSpeed per step) and
//    MountainCarStepBound's distance (mountain_car_bound.h), or the time limit if sooner;
//    CartPole-v1 earns at most +1 per step left; Acrobot-v1 at most 0.
// The result is exact for the grid: no tree of this form scores higher on the search set than
// best[0]. Between grid points it is a lower bound on what depth-2 trees can reach.
#ifndef XRL_CORE_TUNE_EXHAUSTIVE_DEPTH2_H_
#define XRL_CORE_TUNE_EXHAUSTIVE_DEPTH2_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/tune/compact_tree.h"
#include "core/util/cancel_token.h"

namespace xrl::tune {

struct ExhaustiveDepth2Options {
  std::string env_id = "MountainCar-v0";
  // The search set, as TuneOptions': episode i reset with search_seed + i, 1..100000 episodes.
  int search_episodes = 200;
  uint64_t search_seed = 70000;
  // Thresholds per feature, 2..1000: the midpoints of grid_size equal cells spanning
  // [low[f], high[f]].
  int grid_size = 16;
  // Per-feature range of the grid, obs_dim entries each with low < high, finite; empty: the
  // observation space's bounds (an error if one is infinite).
  std::vector<double> low;
  std::vector<double> high;
  // Best trees returned, 1..1000.
  int keep = 10;
  // Pruning by bounds (off: every tree is simulated in full; the result is the same).
  bool prune = true;
  // MountainCar-v0: cells per axis of the MountainCarStepBound that tightens the speed-limit
  // bound (0: the speed limit only), 0 or 2..20000. Built once per search (1500: ~2.25M cells).
  int bound_cells = 1500;
  // With prune: first enumerate on every other grid threshold (an eighth of the trees) and start
  // the full enumeration's pruning from that keep-th best, which the full result cannot be below
  // (the result is the same; grid_size >= 4).
  bool warm_start = true;

  // InvalidArgumentError naming the first out-of-range field and its allowed range.
  absl::Status Validate() const;
};

struct ScoredTree {
  CompactTree tree;
  double search_return = 0.0;  // mean over the search set
};

struct ExhaustiveDepth2Result {
  // The keep best trees, highest search return first (ties: enumeration order), each with only
  // its reachable nodes (CompactTree::Reachable). Two of them may still act alike on the search
  // set (e.g. a split whose one leaf no episode reaches, and the leaf it could be).
  std::vector<ScoredTree> best;
  std::vector<std::vector<double>> grid;  // the thresholds tried, per feature
  int64_t trees = 0;                      // trees enumerated
  int64_t duplicates = 0;                 // of which skipped as duplicates
  int64_t pruned = 0;                     // of which stopped early by the bound
  int64_t steps = 0;                      // environment steps simulated (warm start included)
  // The proven upper bound on the mean search return of any policy at all: the bounds at the
  // episodes' start states (+inf with prune off or for an environment without a bound).
  double return_bound = 0.0;
  double wall_seconds = 0.0;
};

struct ExhaustiveProgress {
  int roots_done = 0;  // root (feature, threshold) choices finished
  int roots = 0;       // of d * grid_size
  int64_t trees = 0;
  double best_search_return = 0.0;  // -inf until a tree completes
};

// Runs the enumeration. `cancel` (may be null) is checked for every child shape: once set,
// returns CancelledError. `on_progress` (may be null) runs after every root choice. Single
// thread; deterministic. Cost: the MountainCar-v0 row of bench/RESULTS.md.
absl::StatusOr<ExhaustiveDepth2Result> ExhaustiveDepth2(
    const ExhaustiveDepth2Options& options, const util::CancelToken* cancel = nullptr,
    const std::function<void(const ExhaustiveProgress&)>& on_progress = nullptr);

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_EXHAUSTIVE_DEPTH2_H_
