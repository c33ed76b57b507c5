#include "core/imitation/continuous_dagger.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/eval/evaluate_continuous.h"
#include "core/imitation/action_values.h"
#include "core/imitation/dagger_checkpoint.h"
#include "core/random/pcg64.h"
#include "core/students/linear_regression.h"
#include "core/students/r_squared.h"
#include "core/students/tree.h"

namespace xrl::imitation {
namespace {

constexpr std::string_view kContinuousDaggerKind = "continuous_dagger";

double TrainRSquared(const rl::ContinuousPolicy& student, const data::ContinuousDataset& d) {
  std::vector<double> predicted, labels(d.actions.begin(), d.actions.end());
  std::vector<float> a(d.action_dim);
  for (int i = 0; i < d.size(); ++i) {
    student.Act(d.row(i), a);
    predicted.insert(predicted.end(), a.begin(), a.end());
  }
  return students::RSquared(labels, predicted, d.action_dim);
}

}  // namespace

template <typename Model>
absl::StatusOr<ContinuousDaggerResult<Model>> RunContinuousDagger(
    const rl::ContinuousPolicy& teacher, const ContinuousStudentFitter<Model>& fit,
    const DaggerOptions& options, const util::CancelToken* cancel,
    const std::function<void(const ContinuousDaggerRound&)>& on_round,
    const rl::TrainCheckpointing* checkpointing) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(teacher.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (!env.continuous_actions() || teacher.obs_dim() != env.obs_dim() ||
      teacher.action_dim() != env.action_dim()) {
    return absl::InvalidArgumentError("teacher dimensions do not match its environment");
  }
  ContinuousDaggerResult<Model> result;
  data::ContinuousDataset& d = result.dataset;
  d.env_id = teacher.env_id();
  d.obs_dim = env.obs_dim();
  d.action_dim = env.action_dim();
  random::Pcg64 coins(options.seed);
  std::optional<Model> student;  // the previous round's
  double best_return = 0.0;
  uint64_t episode = 0;
  std::vector<float> obs(d.obs_dim), label(d.action_dim), action(d.action_dim);
  env.Reset(options.rollout_seed, obs);
  const std::string config =
      absl::StrCat(ToJson(options).dump(), "\n", checkpointing ? checkpointing->context : "");
  absl::StatusOr<int> start =
      ResumeDagger(kContinuousDaggerKind, config, checkpointing, options, fit, env, &result,
                   &student, &coins, &obs, &episode, &best_return);
  if (!start.ok()) return start.status();
  for (int it = *start; it < options.iterations; ++it) {
    ContinuousDaggerRound round;
    round.iteration = it;
    round.beta = it == 0 ? 1.0 : std::pow(options.beta_decay, it);
    int teacher_steps = 0;
    for (int t = 0; t < options.steps_per_iteration; ++t) {
      if (cancel != nullptr && t % 1000 == 0 && cancel->cancelled()) {
        return absl::CancelledError("dagger cancelled");
      }
      teacher.Act(obs, label);
      if (absl::Status s = env.ValidateAction(label); !s.ok()) return s;
      d.obs.insert(d.obs.end(), obs.begin(), obs.end());
      d.actions.insert(d.actions.end(), label.begin(), label.end());
      d.episode_ids.push_back(static_cast<int>(episode));
      if (options.viper) {
        absl::StatusOr<std::vector<double>> q = ContinuousActionValues(
            env, teacher, CandidateActions(env.spec().action_box, label), options.q);
        if (!q.ok()) return q.status();
        result.weights.push_back(ActionGap(*q));
      }
      bool by_teacher = round.beta >= 1.0;
      if (!by_teacher && round.beta > 0.0) by_teacher = coins.NextDouble() < round.beta;
      teacher_steps += by_teacher;
      if (by_teacher) {
        action = label;
      } else {
        student->Act(obs, action);
      }
      const envs::StepResult r = env.Step(std::span<const float>(action), obs);
      if (r.terminated || r.truncated) {
        ++episode;
        env.Reset(options.rollout_seed + episode, obs);
      }
    }
    round.rows = d.size();
    round.teacher_share = static_cast<double>(teacher_steps) / options.steps_per_iteration;
    const std::span<const double> weights = FitWeights(result.weights);
    if (options.viper) {
      double sum = 0.0;
      for (double w : result.weights) sum += w;
      round.mean_weight = sum / d.size();
    }
    absl::StatusOr<Model> fitted = fit(d, weights);
    if (!fitted.ok()) return fitted.status();
    round.train_r_squared = TrainRSquared(*fitted, d);
    absl::StatusOr<eval::EvalResult> e =
        eval::EvaluateContinuous(*fitted, {options.eval_episodes, options.eval_seed}, cancel);
    if (!e.ok()) return e.status();
    round.eval_mean_return = e->mean;
    round.eval_std_return = e->std;
    if (it == 0 || e->mean > best_return) {
      best_return = e->mean;
      result.best = *fitted;
      result.best_iteration = it;
    }
    student = *std::move(fitted);
    result.rounds.push_back(round);
    if (on_round) on_round(round);
    if (absl::Status s = SaveDaggerIfDue(kContinuousDaggerKind, config, checkpointing, options, it,
                                         coins, env, obs, episode, best_return, result);
        !s.ok()) {
      return s;
    }
  }
  return result;
}

template absl::StatusOr<ContinuousDaggerResult<students::RegressionTree>> RunContinuousDagger(
    const rl::ContinuousPolicy&, const ContinuousStudentFitter<students::RegressionTree>&,
    const DaggerOptions&, const util::CancelToken*,
    const std::function<void(const ContinuousDaggerRound&)>&, const rl::TrainCheckpointing*);
template absl::StatusOr<ContinuousDaggerResult<students::LinearStudent>> RunContinuousDagger(
    const rl::ContinuousPolicy&, const ContinuousStudentFitter<students::LinearStudent>&,
    const DaggerOptions&, const util::CancelToken*,
    const std::function<void(const ContinuousDaggerRound&)>&, const rl::TrainCheckpointing*);

}  // namespace xrl::imitation
