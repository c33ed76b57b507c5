// Resumable DAgger and VIPER (xrld's distill jobs): what a run saves between rounds. The
// aggregated dataset, its weights, the rounds so far and where the rollout stands (the
// environment's state and generator, the coin generator, the episode counter) travel as exact
// bits; the students are not saved, since the fits are deterministic: a resumed run refits the
// previous round's student and the best one from the rows they were fitted to, and so ends with
// the same model, bit for bit, as a run never interrupted.
#ifndef XRL_CORE_IMITATION_DAGGER_CHECKPOINT_H_
#define XRL_CORE_IMITATION_DAGGER_CHECKPOINT_H_

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "core/envs/env.h"
#include "core/eval/action_kind.h"
#include "core/imitation/dagger.h"
#include "core/random/pcg64.h"
#include "core/rl/action_space.h"
#include "core/rl/train_checkpoint.h"

namespace xrl::imitation {

// Where the rollout stands after `rounds_done` rounds.
struct DaggerPosition {
  int rounds_done = 0;
  std::array<uint64_t, 4> coins{};  // Pcg64::RawState of the mixture's coin generator
  envs::EnvSnapshot env;
  std::vector<float> obs;  // the environment's current observation
  uint64_t episode = 0;    // episodes begun so far (the next reset's seed offset)
  double best_return = 0.0;
  int best_iteration = 0;
};

// The weights a round fits with: `weights` (VIPER's, one per row), or none when there are none or
// VIPER found no state where the action matters (all zero).
std::span<const double> FitWeights(std::span<const double> weights);

// A checkpoint of a run of the kind (named by ActionKind<Space>::kDaggerKind: "dagger",
// "continuous_dagger") configured by `config` (the options and whatever else the run depends on,
// as text). Load refuses, leaving the outputs in an unspecified state, a damaged one (DataLoss) or
// one of another kind or configuration (FailedPrecondition). The layout is the same for both
// kinds but for the labels (int64 action ids, or float32 action components) and the round's
// train figure (train_accuracy, train_r_squared).
template <rl::ActionSpace Space>
std::string SaveDagger(std::string_view config, const DaggerPosition& p,
                       const eval::DatasetOf<Space>& d, const std::vector<double>& weights,
                       const std::vector<DaggerRoundOf<Space>>& rounds);
template <rl::ActionSpace Space>
absl::Status LoadDagger(std::string_view config, std::string_view bytes, DaggerPosition* p,
                        eval::DatasetOf<Space>* d, std::vector<double>* weights,
                        std::vector<DaggerRoundOf<Space>>* rounds);

// The first `rows` rows of `d` (the data a round fitted to).
template <rl::ActionSpace Space>
eval::DatasetOf<Space> Prefix(const eval::DatasetOf<Space>& d, int rows);

// RunDagger's resume: when checkpointing->resume_from is given, restores `result` (its
// dataset must hold the run's dimensions), `env`, `coins`, `obs`, `episode` and `best_return`,
// refits the last and the best round's students, tells on_resume, and returns the round to go on
// from. A checkpoint that cannot be used leaves the run at its start (round 0, `env` reset with
// options.rollout_seed) and is only told to on_resume; a refit's error is returned.
template <typename Model, typename Result, typename Fit>
absl::StatusOr<int> ResumeDagger(std::string_view config,
                                 const rl::TrainCheckpointing* checkpointing,
                                 const DaggerOptions& options, const Fit& fit, envs::Env& env,
                                 Result* result, std::optional<Model>* student,
                                 random::Pcg64* coins, std::vector<float>* obs, uint64_t* episode,
                                 double* best_return) {
  using Space = typename Result::Space;
  if (checkpointing == nullptr || checkpointing->resume_from.empty()) return 0;
  DaggerPosition p;
  Result saved;
  saved.dataset = result->dataset;
  absl::Status resumed = LoadDagger<Space>(config, checkpointing->resume_from, &p, &saved.dataset,
                                           &saved.weights, &saved.rounds);
  const std::optional<random::Pcg64> saved_coins = random::Pcg64::FromRawState(p.coins);
  if (resumed.ok() && !saved_coins.has_value()) {
    resumed = absl::DataLossError("DAgger checkpoint: bad generator state");
  }
  if (resumed.ok()) resumed = env.Restore(p.env);
  int start = 0;
  if (resumed.ok()) {
    const int best_rows = saved.rounds[p.best_iteration].rows;
    const std::span<const double> all(saved.weights);
    absl::StatusOr<Model> last = fit(saved.dataset, FitWeights(all));
    if (!last.ok()) return last.status();
    absl::StatusOr<Model> best = fit(Prefix<Space>(saved.dataset, best_rows),
                                     FitWeights(all.empty() ? all : all.subspan(0, best_rows)));
    if (!best.ok()) return best.status();
    *result = std::move(saved);
    result->best = *std::move(best);
    result->best_iteration = p.best_iteration;
    *student = *std::move(last);
    *coins = *saved_coins;
    *obs = p.obs;
    *episode = p.episode;
    *best_return = p.best_return;
    start = p.rounds_done;
  } else {
    env.Reset(options.rollout_seed, *obs);  // Restore may have failed half way
  }
  if (checkpointing->on_resume) {
    rl::ResumeInfo info;
    info.resume_error = resumed;
    info.resumed_timesteps = static_cast<int64_t>(start) * options.steps_per_iteration;
    checkpointing->on_resume(info);
  }
  return start;
}

// RunDagger's save after round `it` (when due, and not after the last round).
template <typename Result>
absl::Status SaveDaggerIfDue(std::string_view config, const rl::TrainCheckpointing* checkpointing,
                             const DaggerOptions& options, int it, const random::Pcg64& coins,
                             const envs::Env& env, const std::vector<float>& obs, uint64_t episode,
                             double best_return, const Result& result) {
  if (checkpointing == nullptr || !checkpointing->save || !checkpointing->due ||
      it + 1 >= options.iterations || !checkpointing->due()) {
    return absl::OkStatus();
  }
  const DaggerPosition p{it + 1,  coins.RawState(), env.Save(),           obs,
                         episode, best_return,      result.best_iteration};
  return checkpointing->save(
      SaveDagger<typename Result::Space>(config, p, result.dataset, result.weights, result.rounds));
}

}  // namespace xrl::imitation

#endif  // XRL_CORE_IMITATION_DAGGER_CHECKPOINT_H_
