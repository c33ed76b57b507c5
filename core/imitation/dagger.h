// DAgger and VIPER: imitation beyond behaviour cloning. A student trained only on the teacher's
// own states errs in states the teacher never visits; DAgger rolls out a mixture of teacher and
// current student, labels every visited state with the teacher's action, aggregates and refits.
// VIPER additionally weights each sample by how much the action matters there, max_a Q - min_a Q
// (see action_values.h), so the student spends its few leaves on the states that count. One loop
// serves both action kinds.
// (VIPER resamples the dataset in proportion to the weights; we pass them to the fit as sample
// weights instead, which is the same objective in expectation and deterministic.)
#ifndef XRL_CORE_IMITATION_DAGGER_H_
#define XRL_CORE_IMITATION_DAGGER_H_

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/eval/action_kind.h"
#include "core/imitation/action_values.h"
#include "core/rl/action_space.h"
#include "core/rl/train_checkpoint.h"
#include "core/util/cancel_token.h"

namespace xrl::imitation {

struct DaggerOptions {
  // Fit-rollout rounds, 1..100. Round 0 rolls out the teacher alone (beta = 1): behaviour cloning.
  int iterations = 10;
  // Environment steps rolled out (and labelled) per round, 1..1,000,000.
  int steps_per_iteration = 10000;
  // Round i acts with the teacher with probability beta_i = beta_decay^i per step, else with the
  // student of round i - 1. [0, 1]; 0 makes every round after the first pure student rollouts.
  double beta_decay = 0.5;
  // Episode k of the rollouts (counted across rounds) is reset with rollout_seed + k; the default
  // makes round 0 the collect job's dataset exactly.
  uint64_t rollout_seed = 20000;
  // Each round's student is evaluated over eval_episodes (1..10000) episodes reset with
  // eval_seed + j, separate from the final evaluation's seeds (10000 + j); the best is kept.
  int eval_episodes = 100;
  uint64_t eval_seed = 50000;
  // Seeds the teacher/student coin flips of the mixture.
  uint64_t seed = 0;
  // VIPER: weight samples by the action gap.
  bool viper = false;
  ActionValueOptions q;

  absl::Status Validate() const;
  bool operator==(const DaggerOptions&) const = default;
};

nlohmann::json ToJson(const DaggerOptions& o);
// Overrides the fields present (ToJson's keys: "q_estimator", "gamma", "horizon" for `q`); an
// unknown key, a wrong type or an unknown q_estimator is an InvalidArgumentError naming the key,
// and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, DaggerOptions* o);

// One round's figures; the train figure is the kind's fit-quality measure (DaggerRoundOf).
struct DaggerRoundFigures {
  int iteration = 0;
  double beta = 1.0;
  int rows = 0;                   // aggregated dataset size after this round's rollouts
  double teacher_share = 1.0;     // fraction of this round's steps where the teacher acted
  double eval_mean_return = 0.0;  // the round's student over the selection episodes
  double eval_std_return = 0.0;
  double mean_weight = 1.0;  // VIPER: mean action gap of the aggregated samples; 1 for DAgger
};

template <rl::ActionSpace Space>
struct DaggerRoundOf;

template <>
struct DaggerRoundOf<rl::Discrete> : DaggerRoundFigures {
  double train_accuracy = 0.0;  // on the aggregated dataset (weighted by the sample weights)
};

template <>
struct DaggerRoundOf<rl::Box> : DaggerRoundFigures {
  // The student's (clipped) actions against the labels, R^2 averaged over components (unweighted).
  double train_r_squared = 0.0;
};

using DaggerRound = DaggerRoundOf<rl::Discrete>;
using ContinuousDaggerRound = DaggerRoundOf<rl::Box>;

// The round's train figure: the kind's field.
inline double& TrainFigure(DaggerRound& r) { return r.train_accuracy; }
inline double& TrainFigure(ContinuousDaggerRound& r) { return r.train_r_squared; }

nlohmann::json ToJson(const DaggerRound& r);

// Model: a student of either kind (DecisionTree, LogisticRegression; RegressionTree,
// LinearStudent), an rl::Policy or rl::ContinuousPolicy.
template <typename Model>
struct DaggerResult {
  using Space = eval::SpaceOf<Model>;
  std::optional<Model> best;  // always set in a returned result
  int best_iteration = 0;
  std::vector<DaggerRoundOf<Space>> rounds;
  eval::DatasetOf<Space> dataset;  // every labelled state, in rollout order
  std::vector<double> weights;     // VIPER: per row (empty otherwise)
};

// Fits a student to the aggregated data (`weights` empty: unweighted).
template <typename Model>
using StudentFitter = std::function<absl::StatusOr<Model>(
    const eval::DatasetOf<eval::SpaceOf<Model>>&, std::span<const double> weights)>;

// Runs DAgger (or VIPER with options.viper) for `teacher` on its environment, in the kind Model
// acts in. For continuous actions the labels are the teacher's deterministic action (its clipped
// mean), and VIPER's max_a Q(s, a) - min_a Q(s, a) is taken over CandidateActions (the teacher's
// action and a 5-point grid over each action dimension's bounds; a continuous max is not
// enumerable, and the bounds are where bang-bang control and its opposite lie).
// `on_round` (optional) is called after each round. Deterministic for fixed options, also when
// resumed from a checkpoint (`checkpointing`, may be null; saved between rounds, see
// dagger_checkpoint.h; its resumed_timesteps count rollout steps). Checks `cancel` every 1,000
// steps.
template <typename Model>
absl::StatusOr<DaggerResult<Model>> RunDagger(
    const typename eval::SpaceOf<Model>::Policy& teacher, const StudentFitter<Model>& fit,
    const DaggerOptions& options, const util::CancelToken* cancel = nullptr,
    const std::function<void(const DaggerRoundOf<eval::SpaceOf<Model>>&)>& on_round = {},
    const rl::TrainCheckpointing* checkpointing = nullptr);

}  // namespace xrl::imitation

#endif  // XRL_CORE_IMITATION_DAGGER_H_
