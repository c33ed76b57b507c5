#include "core/tune/best_start.h"

#include <chrono>
#include <utility>

#include "core/tune/exhaustive_depth2.h"
#include "core/tune/return_evaluator.h"

namespace xrl::tune {
namespace {

constexpr int kBoundCells = 300;  // MountainCarStepBound cells per axis for the search

double SecondsSince(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

StartOutcome OutcomeOf(StartKind kind, const TuneResult& r, double seconds) {
  return {.kind = kind,
          .start_search_return = r.start_search_return,
          .search_return = r.search_return,
          .evaluations = r.evaluations,
          .seconds = seconds};
}

}  // namespace

std::string_view StartKindName(StartKind kind) {
  switch (kind) {
    case StartKind::kImitation:
      return "imitation";
    case StartKind::kExhaustiveGrid:
      return "exhaustive_grid";
  }
  return "imitation";
}

int MaxStarts(std::string_view env_id, int max_depth, const TuneOptions& options) {
  return env_id == "MountainCar-v0" && max_depth == 2 && options.exhaustive_grid > 0 ? 2 : 1;
}

absl::StatusOr<BestStartResult> TuneFromBestStart(
    const students::DecisionTree& imitation, int max_depth, const TuneOptions& options,
    const util::CancelToken* cancel,
    const std::function<void(int start, const TuneProgress&)>& on_progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  const auto progress_of = [&on_progress](int start) -> std::function<void(const TuneProgress&)> {
    if (!on_progress) return nullptr;
    return [&on_progress, start](const TuneProgress& p) { on_progress(start, p); };
  };
  absl::StatusOr<TuneResult> first = TuneTree(imitation, options, cancel, progress_of(0));
  if (!first.ok()) return first.status();
  BestStartResult result;
  result.starts.push_back(OutcomeOf(StartKind::kImitation, *first, first->wall_seconds));
  result.start_tree = imitation;
  result.tuned = *std::move(first);

  absl::StatusOr<ReturnEvaluator> evaluator =
      ReturnEvaluator::Create(imitation.env_id(), options.search_episodes, options.search_seed);
  if (!evaluator.ok()) return evaluator.status();
  if (MaxStarts(imitation.env_id(), max_depth, options) > 1 &&
      result.tuned.search_return < evaluator->ReturnCeiling()) {
    const auto search_start = std::chrono::steady_clock::now();
    ExhaustiveDepth2Options ex;
    ex.env_id = imitation.env_id();
    ex.search_episodes = options.search_episodes;
    ex.search_seed = options.search_seed;
    ex.grid_size = options.exhaustive_grid;
    ex.keep = 1;
    // The cells only change how early hopeless trees stop, never the result. Measured at grid 8
    // on 200 episodes: 13.1 s of CPU with 300 cells, 16.7 s with 1500 (the bound's own build),
    // 15.5 s with the speed limit alone.
    ex.bound_cells = kBoundCells;
    absl::StatusOr<ExhaustiveDepth2Result> found = ExhaustiveDepth2(ex, cancel);
    if (!found.ok()) return found.status();
    if (found->best.empty()) return absl::InternalError("the exhaustive search kept no tree");
    // Invariant: every tree of the search has depth <= 2 and its features and actions fit the
    // environment, so it is a valid start of the requested depth.
    students::DecisionTree grid_best = found->best.front().tree.ToDecisionTree(
        imitation.env_id(), imitation.obs_dim(), imitation.num_actions());
    absl::StatusOr<TuneResult> second = TuneTree(grid_best, options, cancel, progress_of(1));
    if (!second.ok()) return second.status();
    result.starts.push_back(
        OutcomeOf(StartKind::kExhaustiveGrid, *second, SecondsSince(search_start)));
    if (second->search_return > result.tuned.search_return) {
      result.start = StartKind::kExhaustiveGrid;
      result.start_tree = std::move(grid_best);
      result.tuned = *std::move(second);
    }
  }
  result.wall_seconds = SecondsSince(clock_start);
  return result;
}

}  // namespace xrl::tune
