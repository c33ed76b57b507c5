// Return tuning from the best of several starts. The imitation tree is always the first start.
// For a depth-2 tune (the job's max_depth is 2) of MountainCar-v0, the one environment whose
// exhaustive depth-2 search (exhaustive_depth2.h) is cheap thanks to its proven bound, the best
// tree of that search on a coarse grid (TuneOptions::exhaustive_grid thresholds per feature) over
// the same search set is a second start, unless tuning the first already reached the
// environment's ceiling. Each start is tuned with the same options, its own budget included; the
// tuned tree with the higher search return wins (ties: the earlier start). Both are tuned rather
// than the starts compared because the starts differ in shape: on MountainCar-v0 the 8-point
// grid's best starts below the imitation tree on the search set (-139.5 against -115.5) and
// tunes well above it (-101.1 against -115.5, bench/RESULTS.md).
// Cost: at most two tunes plus one search (grid 8, 200 episodes: 79,872 trees, ~13 s of CPU).
#ifndef XRL_CORE_TUNE_BEST_START_H_
#define XRL_CORE_TUNE_BEST_START_H_

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/students/tree.h"
#include "core/tune/tune_tree.h"
#include "core/util/cancel_token.h"

namespace xrl::tune {

enum class StartKind {
  kImitation,       // the tree given (an imitation tree)
  kExhaustiveGrid,  // the exhaustive depth-2 search's best tree on the grid
};

// "imitation", "exhaustive_grid".
std::string_view StartKindName(StartKind kind);

struct StartOutcome {
  StartKind kind = StartKind::kImitation;
  double start_search_return = 0.0;  // the start's mean return over the search set
  double search_return = 0.0;        // after tuning it
  int64_t evaluations = 0;           // the tune's search-set evaluations
  // Wall time of this start: its tune, and for kExhaustiveGrid the search that found it.
  double seconds = 0.0;
};

struct BestStartResult {
  TuneResult tuned;  // the winning start's tune (its tree is the job's tree)
  StartKind start = StartKind::kImitation;
  std::optional<students::DecisionTree> start_tree;  // the winning start, always set
  std::vector<StartOutcome> starts;                  // every start tried, in order
  double wall_seconds = 0.0;
};

// How many starts TuneFromBestStart may try for these settings: 2 when the exhaustive start
// applies (env_id "MountainCar-v0", max_depth 2, options.exhaustive_grid > 0), else 1.
int MaxStarts(std::string_view env_id, int max_depth, const TuneOptions& options);

// Tunes from each start in turn (see the top of this file). `max_depth` is the depth the tree
// was asked for (the job's), not the depth it has. Deterministic for the same arguments.
// `cancel` (may be null) as TuneTree's; `on_progress` (may be null) gets the index of the start
// being tuned (0-based, below MaxStarts) with that tune's progress. Errors: TuneTree's.
absl::StatusOr<BestStartResult> TuneFromBestStart(
    const students::DecisionTree& imitation, int max_depth, const TuneOptions& options,
    const util::CancelToken* cancel = nullptr,
    const std::function<void(int start, const TuneProgress&)>& on_progress = nullptr);

}  // namespace xrl::tune

#endif  // XRL_CORE_TUNE_BEST_START_H_
