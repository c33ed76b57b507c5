// DAgger for continuous actions: rounds of rolling out a teacher/student mixture (teacher with
// probability beta_i = beta_decay^i per step), labelling every visited state with the teacher's
// deterministic action (its clipped mean), aggregating and refitting a regression student; the
// round whose student scores best on separate selection episodes is kept. Round 0 (beta = 1) is
// behaviour cloning on the teacher's own states. With options.viper every state is weighted by
// how much the action matters there, max_a Q(s, a) - min_a Q(s, a) over CandidateActions (the
// teacher's action and a 5-point grid over each action dimension's bounds; a continuous max is
// not enumerable, and the bounds are where bang-bang control and its opposite lie), Q estimated
// as options.q says (the critic look-ahead by default).
#ifndef XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_
#define XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/continuous_dataset.h"
#include "core/imitation/dagger.h"
#include "core/rl/continuous_policy.h"
#include "core/util/cancel_token.h"

namespace xrl::imitation {

struct ContinuousDaggerRound {
  int iteration = 0;
  double beta = 1.0;
  int rows = 0;                   // aggregated dataset size after this round's rollouts
  double teacher_share = 1.0;     // fraction of this round's steps where the teacher acted
  double eval_mean_return = 0.0;  // the round's student over the selection episodes
  double eval_std_return = 0.0;
  double train_r_squared = 0.0;  // the student's (clipped) actions against the labels
  double mean_weight = 1.0;      // VIPER: the mean sample weight after this round; 1 for DAgger
};

template <typename Model>
struct ContinuousDaggerResult {
  std::optional<Model> best;  // always set in a returned result
  int best_iteration = 0;
  std::vector<ContinuousDaggerRound> rounds;
  data::ContinuousDataset dataset;  // every labelled state, in rollout order
  std::vector<double> weights;      // VIPER: one per row of `dataset`; empty otherwise
};

template <typename Model>
using ContinuousStudentFitter = std::function<absl::StatusOr<Model>(
    const data::ContinuousDataset&, std::span<const double> weights)>;

// `options` as for RunDagger (iterations, steps_per_iteration, beta_decay, rollout_seed,
// eval_episodes, eval_seed, seed, viper, q). Model must be an
// rl::ContinuousPolicy (RegressionTree, LinearStudent). Deterministic for fixed options, also
// when resumed (`checkpointing`, as for RunDagger). Checks `cancel` every 1,000 steps.
template <typename Model>
absl::StatusOr<ContinuousDaggerResult<Model>> RunContinuousDagger(
    const rl::ContinuousPolicy& teacher, const ContinuousStudentFitter<Model>& fit,
    const DaggerOptions& options, const util::CancelToken* cancel = nullptr,
    const std::function<void(const ContinuousDaggerRound&)>& on_round = {},
    const rl::TrainCheckpointing* checkpointing = nullptr);

}  // namespace xrl::imitation

#endif  // XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_
