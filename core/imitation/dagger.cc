#include "core/imitation/dagger.h"

#include <cmath>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/eval/evaluate.h"
#include "core/eval/fidelity.h"
#include "core/imitation/dagger_checkpoint.h"
#include "core/random/pcg64.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"
#include "core/util/json_reader.h"

namespace xrl::imitation {
namespace {

absl::Status Range(const char* name, double v, double lo, double hi) {
  if (v >= lo && v <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(name, " = ", v, " is out of range: allowed ", lo, "..", hi));
}

// The student's fit to the aggregated data: agreement weighted by the fit's weights (Discrete),
// R^2 of its actions (Box; unweighted, as r2_score without sample weights).
template <typename Model>
double TrainFigureOf(const Model& student, const eval::DatasetOf<eval::SpaceOf<Model>>& d,
                     std::span<const double> weights) {
  using Space = eval::SpaceOf<Model>;
  using Kind = eval::ActionKind<Space>;
  eval::Actor<Space> actor(Kind::Outputs(d));
  eval::FidelityMeter<Space> meter(Kind::Outputs(d));
  for (int i = 0; i < d.size(); ++i) {
    if constexpr (Space::kContinuous) {
      meter.Add(actor.Act(student, d.row(i)), Kind::Label(d, i));
    } else {
      meter.Add(actor.Act(student, d.row(i)), Kind::Label(d, i),
                weights.empty() ? 1.0 : weights[i]);
    }
  }
  if constexpr (Space::kContinuous) {
    return meter.Result().r_squared;
  } else {
    return meter.Result().agreement;
  }
}

}  // namespace

absl::Status DaggerOptions::Validate() const {
  if (absl::Status s = Range("iterations", iterations, 1, 100); !s.ok()) return s;
  if (absl::Status s = Range("steps_per_iteration", steps_per_iteration, 1, 1000000); !s.ok())
    return s;
  if (absl::Status s = Range("beta_decay", beta_decay, 0.0, 1.0); !s.ok()) return s;
  if (absl::Status s = Range("eval_episodes", eval_episodes, 1, 10000); !s.ok()) return s;
  return q.Validate();
}

nlohmann::json ToJson(const DaggerOptions& o) {
  return {{"iterations", o.iterations},
          {"steps_per_iteration", o.steps_per_iteration},
          {"beta_decay", o.beta_decay},
          {"rollout_seed", o.rollout_seed},
          {"eval_episodes", o.eval_episodes},
          {"eval_seed", o.eval_seed},
          {"seed", o.seed},
          {"viper", o.viper},
          {"q_estimator", QEstimatorName(o.q.estimator)},
          {"gamma", o.q.gamma},
          {"horizon", o.q.horizon}};
}

absl::Status ApplyJson(const nlohmann::json& j, DaggerOptions* o) {
  DaggerOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("iterations", &read.iterations);
  r.ReadOptional("steps_per_iteration", &read.steps_per_iteration);
  r.ReadOptional("beta_decay", &read.beta_decay);
  r.ReadOptional("rollout_seed", &read.rollout_seed);
  r.ReadOptional("eval_episodes", &read.eval_episodes);
  r.ReadOptional("eval_seed", &read.eval_seed);
  r.ReadOptional("seed", &read.seed);
  r.ReadOptional("viper", &read.viper);
  if (std::string name; r.ReadOptional("q_estimator", &name)) {
    absl::StatusOr<QEstimator> estimator = ParseQEstimator(name);
    r.Merge("", estimator.status());  // its message names the key
    if (estimator.ok()) read.q.estimator = *estimator;
  }
  r.ReadOptional("gamma", &read.q.gamma);
  r.ReadOptional("horizon", &read.q.horizon);
  r.RejectUnknownKeys();
  if (r.ok()) *o = read;
  return r.status();
}

nlohmann::json ToJson(const DaggerRound& r) {
  return {{"iteration", r.iteration},
          {"beta", r.beta},
          {"rows", r.rows},
          {"teacher_share", r.teacher_share},
          {"eval_mean_return", r.eval_mean_return},
          {"eval_std_return", r.eval_std_return},
          {"train_accuracy", r.train_accuracy},
          {"mean_weight", r.mean_weight}};
}

template <typename Model>
absl::StatusOr<DaggerResult<Model>> RunDagger(
    const typename eval::SpaceOf<Model>::Policy& teacher, const StudentFitter<Model>& fit,
    const DaggerOptions& options, const util::CancelToken* cancel,
    const std::function<void(const DaggerRoundOf<eval::SpaceOf<Model>>&)>& on_round,
    const rl::TrainCheckpointing* checkpointing) {
  using Space = eval::SpaceOf<Model>;
  using Kind = eval::ActionKind<Space>;
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = envs::MakeEnv(teacher.env_id());
  if (!made.ok()) return made.status();
  envs::Env& env = **made;
  if (env.continuous_actions() != Space::kContinuous || teacher.obs_dim() != env.obs_dim() ||
      Kind::Outputs(teacher) != Kind::Outputs(env)) {
    return absl::InvalidArgumentError("teacher dimensions do not match its environment");
  }
  DaggerResult<Model> result;
  eval::DatasetOf<Space>& d = result.dataset;
  d.env_id = teacher.env_id();
  d.obs_dim = env.obs_dim();
  Kind::SetOutputs(Kind::Outputs(env), &d);
  random::Pcg64 coins(options.seed);
  std::optional<Model> student;  // the previous round's
  double best_return = 0.0;
  uint64_t episode = 0;
  std::vector<float> obs(d.obs_dim);
  eval::Actor<Space> teacher_actor(Kind::Outputs(env)), student_actor(Kind::Outputs(env));
  env.Reset(options.rollout_seed, obs);
  const std::string config =
      absl::StrCat(ToJson(options).dump(), "\n", checkpointing ? checkpointing->context : "");
  absl::StatusOr<int> start = ResumeDagger(config, checkpointing, options, fit, env, &result,
                                           &student, &coins, &obs, &episode, &best_return);
  if (!start.ok()) return start.status();
  for (int it = *start; it < options.iterations; ++it) {
    DaggerRoundOf<Space> round;
    round.iteration = it;
    round.beta = it == 0 ? 1.0 : std::pow(options.beta_decay, it);
    int teacher_steps = 0;
    for (int t = 0; t < options.steps_per_iteration; ++t) {
      if (cancel != nullptr && t % 1000 == 0 && cancel->cancelled()) {
        return absl::CancelledError("dagger cancelled");
      }
      // For Box a view of teacher_actor's buffer, valid until the teacher acts again.
      const eval::ActionOf<Space> label = teacher_actor.Act(teacher, obs);
      if (absl::Status s = env.ValidateAction(label); !s.ok()) return s;
      d.obs.insert(d.obs.end(), obs.begin(), obs.end());
      Kind::AddLabel(label, &d);
      d.episode_ids.push_back(static_cast<int>(episode));
      if (options.viper) {
        absl::StatusOr<double> w = StateWeight<Space>(env, teacher, label, options.q);
        if (!w.ok()) return w.status();
        result.weights.push_back(*w);
      }
      bool by_teacher = round.beta >= 1.0;
      if (!by_teacher && round.beta > 0.0) by_teacher = coins.NextDouble() < round.beta;
      teacher_steps += by_teacher;
      const eval::ActionOf<Space> action = by_teacher ? label : student_actor.Act(*student, obs);
      const envs::StepResult r = env.Step(action, obs);
      if (r.terminated || r.truncated) {
        // An environment served by another process reports its failure as terminated.
        if (absl::Status s = env.status(); !s.ok()) return s;
        ++episode;
        env.Reset(options.rollout_seed + episode, obs);
      }
    }
    if (absl::Status s = env.status(); !s.ok()) return s;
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
    TrainFigure(round) = TrainFigureOf(*fitted, d, weights);
    absl::StatusOr<eval::EvalResult> e =
        eval::Evaluate<Space>(*fitted, {options.eval_episodes, options.eval_seed}, cancel);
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
    if (absl::Status s = SaveDaggerIfDue(config, checkpointing, options, it, coins, env, obs,
                                         episode, best_return, result);
        !s.ok()) {
      return s;
    }
  }
  return result;
}

#define XRL_INSTANTIATE_RUN_DAGGER(Model)                                                     \
  template absl::StatusOr<DaggerResult<Model>> RunDagger(                                     \
      const eval::SpaceOf<Model>::Policy&, const StudentFitter<Model>&, const DaggerOptions&, \
      const util::CancelToken*,                                                               \
      const std::function<void(const DaggerRoundOf<eval::SpaceOf<Model>>&)>&,                 \
      const rl::TrainCheckpointing*)
XRL_INSTANTIATE_RUN_DAGGER(students::DecisionTree);
XRL_INSTANTIATE_RUN_DAGGER(students::LogisticRegression);
XRL_INSTANTIATE_RUN_DAGGER(students::RegressionTree);
XRL_INSTANTIATE_RUN_DAGGER(students::LinearStudent);
#undef XRL_INSTANTIATE_RUN_DAGGER

}  // namespace xrl::imitation
