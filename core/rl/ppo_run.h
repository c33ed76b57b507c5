// What both PPO trainers (discrete and Gaussian) share: the actor and critic networks with their
// optimisers, rollout collection, GAE and the mini-batch epochs of the update, the iteration loop
// to total_timesteps with progress reports, the best-of-evaluations selection, and resumable
// checkpoints between iterations (see train_checkpoint.h). Only the policy's distribution (how
// actions are sampled, the policy loss and its gradient) is the trainer's. A trainer derives from
// PpoRun<Itself, Teacher> and provides:
//   static constexpr std::string_view kCheckpointKind;  // "ppo", "gaussian_ppo"
//   std::string ConfigJson() const;                      // its whole configuration
//   static int PolicyOutputs(const envs::VectorEnv&);    // the actor's output width
//   void BeginRollout();                                 // before a rollout's first step
//   void SampleAndStep(int t, const Eigen::Map<const Eigen::MatrixXf>& x, int base);
//       // step t: samples an action per environment for the normalised observations x (d x n),
//       // stores them and their log-probabilities (rollout_.log_probs[base + e]), steps venv_
//   MinibatchLosses UpdateMinibatch(const Minibatch&, const PpoLossCoefficients&, double lr);
//       // the policy's gradient into actor_grad_ (and extra_grad_), CriticGradient, then
//       // ApplyGradients(lr)
//   Teacher MakeTeacher(nn::Mlp actor, nn::Mlp critic, Eigen::VectorXf extra,
//                       std::optional<ObservationNormalizer>) const;
//   static const Eigen::VectorXf* ExtraOf(const Teacher&);  // its extra parameters, or null
//   absl::StatusOr<eval::EvalResult> Evaluate(const Teacher&, const util::CancelToken*) const;
#ifndef XRL_CORE_RL_PPO_RUN_H_
#define XRL_CORE_RL_PPO_RUN_H_

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/vector_env.h"
#include "core/eval/evaluate.h"
#include "core/nn/adam.h"
#include "core/nn/mlp.h"
#include "core/random/pcg64.h"
#include "core/rl/minibatches.h"
#include "core/rl/ppo_config.h"
#include "core/rl/ppo_loss.h"
#include "core/rl/rollout_buffer.h"
#include "core/rl/running_stats.h"
#include "core/rl/train_checkpoint.h"
#include "core/rl/train_progress.h"
#include "core/util/byte_codec.h"
#include "core/util/cancel_token.h"

namespace xrl::rl {

// What a PPO run returns.
template <typename Teacher>
struct PpoRunResult {
  // The final policy, or the best evaluated one when eval_interval > 0.
  Teacher teacher;
  std::vector<TrainProgress> curve;  // one entry per iteration
  std::vector<CheckpointEval> checkpoints;
  int64_t selected_timesteps = 0;  // when the returned teacher was taken
  double wall_seconds = 0.0;       // of this run and, when resumed, the runs before it
  ResumeInfo resume;
};

template <typename Derived, typename Teacher>
class PpoRun {
 public:
  using Result = PpoRunResult<Teacher>;

  int64_t resumed_timesteps() const { return resume_.resumed_timesteps; }

  // Continues training from where it stands (the start, or a restored checkpoint) to the end.
  absl::StatusOr<Result> Run(const std::function<void(const TrainProgress&)>& on_progress,
                             const util::CancelToken* cancel,
                             const TrainCheckpointing* checkpointing) {
    start_ = std::chrono::steady_clock::now();
    const int64_t per_rollout = PerRollout();
    const int64_t iterations = Iterations();
    if (!restored_) {
      venv_.Reset(c_.seed);
      ObserveAfterStep();
    }
    for (int64_t it = iterations_done_ + 1; it <= iterations; ++it) {
      if (cancel != nullptr && cancel->cancelled()) {
        return absl::CancelledError("training cancelled");
      }
      // Inside an iteration the token is checked at every rollout step and every minibatch, so a
      // cancel takes effect within one step or one minibatch whatever the iteration's size.
      if (!CollectRollout(cancel)) return absl::CancelledError("training cancelled");
      // An environment served by another process can fail; its error ends the run.
      if (!venv_.status().ok()) return venv_.status();
      timesteps_ += per_rollout;
      const double remaining =
          std::max(0.0, 1.0 - static_cast<double>(timesteps_) / c_.total_timesteps);
      std::optional<TrainProgress> updated = Update(remaining, cancel);
      if (!updated.has_value()) return absl::CancelledError("training cancelled");
      TrainProgress p = *std::move(updated);
      p.iteration = static_cast<int>(it);
      p.timesteps = timesteps_;
      p.total_timesteps = iterations * per_rollout;
      p.episodes = book_.episodes;
      if (!book_.recent_returns.empty()) {
        p.mean_return =
            std::accumulate(book_.recent_returns.begin(), book_.recent_returns.end(), 0.0) /
            book_.recent_returns.size();
        p.mean_length =
            std::accumulate(book_.recent_lengths.begin(), book_.recent_lengths.end(), 0.0) /
            book_.recent_lengths.size();
      }
      p.steps_per_second = timesteps_ / std::max(Seconds(), 1e-9);
      curve_.push_back(p);
      if (on_progress) on_progress(p);
      if (c_.eval_interval > 0 && (timesteps_ >= next_eval_ || it == iterations)) {
        while (next_eval_ <= timesteps_) next_eval_ += c_.eval_interval;
        Teacher snapshot = Snapshot();
        absl::StatusOr<eval::EvalResult> e = derived().Evaluate(snapshot, cancel);
        if (!e.ok()) return e.status();
        evals_.push_back({timesteps_, e->mean});
        if (e->mean >= best_return_) {
          best_return_ = e->mean;
          best_ = std::move(snapshot);
          selected_timesteps_ = timesteps_;
        }
      }
      iterations_done_ = it;
      if (checkpointing != nullptr && checkpointing->save && checkpointing->due &&
          it < iterations && checkpointing->due()) {
        if (absl::Status s = checkpointing->save(Checkpoint()); !s.ok()) return s;
        ++resume_.saved;
      }
    }
    if (c_.eval_interval == 0 || !best_.has_value()) {  // the latter: every evaluation NaN
      best_ = Snapshot();
      selected_timesteps_ = timesteps_;
    }
    return Result{*std::move(best_),   std::move(curve_), std::move(evals_),
                  selected_timesteps_, Seconds(),         resume_};
  }

  // Everything the rest of the run depends on, between two iterations.
  std::string Checkpoint() const {
    util::ByteWriter out;
    PutHeader(Derived::kCheckpointKind, derived().ConfigJson(), out);
    out.I64(iterations_done_);
    out.I64(timesteps_);
    for (uint64_t word : rng_.RawState()) out.U64(word);
    SaveModel(out);
    PutObsNormalizer(normalizer_, out);
    PutRewardNormalizer(reward_normalizer_, out);
    venv_.Save(out);
    out.F32s(current_obs_);
    PutEpisodes(book_, out);
    PutCurve(curve_, out);
    PutEvals(evals_, out);
    out.F64(best_return_);
    out.I64(next_eval_);
    out.I64(selected_timesteps_);
    const bool has_best = !evals_.empty() && best_.has_value();
    out.U8(has_best ? 1 : 0);
    if (has_best) SaveTeacher(*best_, out);
    out.F64(Seconds());
    return out.Take();
  }

  // Takes a Checkpoint() of the same configuration. On error this trainer is in an unspecified
  // state: make a new one.
  absl::Status Restore(std::string_view bytes) {
    util::ByteReader in(bytes, "training checkpoint");
    if (absl::Status s = CheckHeader(Derived::kCheckpointKind, derived().ConfigJson(), in);
        !s.ok()) {
      return s;
    }
    iterations_done_ = in.I64();
    timesteps_ = in.I64();
    std::array<uint64_t, 4> raw{};
    for (uint64_t& word : raw) word = in.U64();
    RestoreModel(in);
    GetObsNormalizer(in, &normalizer_);
    GetRewardNormalizer(in, &reward_normalizer_);
    if (in.ok()) {
      if (absl::Status s = venv_.Restore(in); !s.ok()) return s;
    }
    in.F32sInto(current_obs_);
    GetEpisodes(in, &book_);
    curve_ = GetCurve(in);
    evals_ = GetEvals(in);
    best_return_ = in.F64();
    next_eval_ = in.I64();
    selected_timesteps_ = in.I64();
    if (in.U8() != 0) best_ = ReadTeacher(in);
    prior_seconds_ = in.F64();
    if (absl::Status s = in.status(/*require_end=*/true); !s.ok()) return s;
    const std::optional<random::Pcg64> rng = random::Pcg64::FromRawState(raw);
    if (!rng.has_value() || iterations_done_ < 1 || iterations_done_ > Iterations() ||
        timesteps_ != iterations_done_ * PerRollout() ||
        static_cast<int64_t>(curve_.size()) != iterations_done_) {
      return absl::DataLossError("training checkpoint: inconsistent progress or generator");
    }
    rng_ = *rng;
    restored_ = true;
    resume_.resumed_timesteps = timesteps_;
    return absl::OkStatus();
  }

 protected:
  // The actor's output width (action logits or means) is Derived::PolicyOutputs(venv).
  // `ortho_init`: orthogonal initialisation (gains sqrt 2 hidden, 0.01 policy output, 1 value
  // output), else PyTorch's uniform fan-in; the actor is initialised first, then the critic, from
  // the run's generator.
  PpoRun(const PpoConfig& config, envs::VectorEnv venv, bool ortho_init)
      : c_(config),
        venv_(std::move(venv)),
        n_(venv_.num_envs()),
        d_(venv_.obs_dim()),
        rng_(config.seed),
        current_obs_(static_cast<size_t>(n_) * d_),
        actor_(d_, config.hidden, Derived::PolicyOutputs(venv_), ActivationOf(config)),
        critic_(d_, config.hidden, 1, ActivationOf(config)),
        actor_grad_(actor_.num_params()),
        critic_grad_(critic_.num_params()),
        rollout_(d_, config.n_steps, n_),
        next_eval_(config.eval_interval) {
    book_.episode_return.assign(n_, 0.0);
    book_.episode_length.assign(n_, 0);
    if (config.normalize_obs) normalizer_.emplace(d_, config.clip_obs);
    if (config.normalize_reward) reward_normalizer_.emplace(n_, config.gamma, config.clip_reward);
    if (ortho_init) {
      actor_.InitOrthogonal(rng_, std::sqrt(2.0), 0.01);
      critic_.InitOrthogonal(rng_, std::sqrt(2.0), 1.0);
    } else {
      actor_.InitUniformFanIn(rng_);
      critic_.InitUniformFanIn(rng_);
    }
    actor_opt_ = nn::Adam(actor_.num_params(), AdamConfig());
    critic_opt_ = nn::Adam(critic_.num_params(), AdamConfig());
  }

  // Gives the policy learnt parameters outside the actor network (the Gaussian's log std),
  // optimised, clipped, checkpointed and handed to MakeTeacher with the networks.
  void SetExtraParams(Eigen::VectorXf init) {
    extra_params_ = std::move(init);
    extra_grad_.resize(extra_params_.size());
    extra_opt_ = nn::Adam(static_cast<int>(extra_params_.size()), AdamConfig());
    has_extra_ = true;
  }

  // The critic's half of a mini-batch update: fills loss->value_loss and loss->d_values and
  // writes critic_grad_. Touches nothing the policy's half does, so the two may run in parallel.
  void CriticGradient(const Minibatch& mb, const PpoLossCoefficients& coef,
                      PpoLossResult<float>* loss) {
    critic_.Forward(mb.obs, &critic_out_, &critic_cache_);
    ValueLoss<float>(critic_out_, mb.returns, coef, loss);
    critic_grad_.setZero();
    critic_.Backward(critic_cache_, loss->d_values, &critic_grad_);
  }

  // Clips the global norm of actor_grad_, extra_grad_ (with extra parameters) and critic_grad_
  // to max_grad_norm and takes one Adam step on each.
  void ApplyGradients(double lr) {
    if (has_extra_) {
      nn::ClipGradNorm({&actor_grad_, &extra_grad_, &critic_grad_}, c_.max_grad_norm);
    } else {
      nn::ClipGradNorm({&actor_grad_, &critic_grad_}, c_.max_grad_norm);
    }
    actor_opt_.Step(actor_.params(), actor_grad_, lr);
    if (has_extra_) extra_opt_.Step(extra_params_, extra_grad_, lr);
    critic_opt_.Step(critic_.params(), critic_grad_, lr);
  }

  // Takes the vector's current observations: updates the normaliser (VecNormalize does so on
  // every reset and step) and stores the normalised copy in current_obs_.
  void ObserveAfterStep() {
    const std::span<const float> raw = venv_.observations();
    if (normalizer_.has_value()) {
      normalizer_->Update(raw, n_);
      normalizer_->Normalize(raw, current_obs_);
    } else {
      std::copy(raw.begin(), raw.end(), current_obs_.begin());
    }
  }

  // Adds environment e's step reward to its episode; an ended episode joins the last 100.
  void RecordStep(int e, double reward, bool ended) {
    book_.episode_return[e] += reward;
    ++book_.episode_length[e];
    if (!ended) return;
    book_.recent_returns.push_back(book_.episode_return[e]);
    book_.recent_lengths.push_back(book_.episode_length[e]);
    if (book_.recent_returns.size() > 100) {
      book_.recent_returns.pop_front();
      book_.recent_lengths.pop_front();
    }
    ++book_.episodes;
    book_.episode_return[e] = 0.0;
    book_.episode_length[e] = 0;
  }

  const PpoConfig c_;
  envs::VectorEnv venv_;
  const int n_;
  const int d_;
  random::Pcg64 rng_;
  std::optional<ObservationNormalizer> normalizer_;
  std::optional<RewardNormalizer> reward_normalizer_;
  std::vector<float> current_obs_;  // row-major n x d == column-major d x n
  nn::Mlp actor_;
  nn::Mlp critic_;
  Eigen::VectorXf extra_params_;  // see SetExtraParams; empty without
  nn::Adam actor_opt_;
  nn::Adam extra_opt_;
  nn::Adam critic_opt_;
  nn::MlpCache<float> actor_cache_;
  Eigen::VectorXf actor_grad_;
  Eigen::VectorXf extra_grad_;
  Eigen::VectorXf critic_grad_;
  RolloutBuffer rollout_;

 private:
  static nn::Activation ActivationOf(const PpoConfig& c) {
    return c.activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu;
  }
  nn::AdamConfig AdamConfig() const { return {0.9, 0.999, c_.adam_epsilon}; }

  // One rollout from current_obs_; false as soon as `cancel` (may be null) is set, checked before
  // every step (the rollout is then incomplete: the run ends).
  bool CollectRollout(const util::CancelToken* cancel) {
    std::vector<double> rewards(n_);
    std::vector<unsigned char> ended(n_);
    std::vector<float> final_norm(d_);
    Eigen::MatrixXf values, final_value;
    derived().BeginRollout();
    for (int t = 0; t < c_.n_steps; ++t) {
      if (cancel != nullptr && cancel->cancelled()) return false;
      const Eigen::Map<const Eigen::MatrixXf> x(current_obs_.data(), d_, n_);
      const int base = t * n_;
      rollout_.obs.middleCols(base, n_) = x;
      critic_.Forward(x, &values);
      for (int e = 0; e < n_; ++e) rollout_.values[base + e] = values(0, e);
      derived().SampleAndStep(t, x, base);
      for (int e = 0; e < n_; ++e) {
        const envs::StepResult& r = venv_.result(e);
        rewards[e] = r.reward;
        ended[e] = r.terminated || r.truncated;
        rollout_.terminated[base + e] = r.terminated;
        rollout_.truncated[base + e] = r.truncated;
        RecordStep(e, r.reward, ended[e]);
      }
      ObserveAfterStep();
      if (reward_normalizer_.has_value()) reward_normalizer_->Apply(rewards, ended);
      for (int e = 0; e < n_; ++e) {
        rollout_.rewards[base + e] = rewards[e];
        rollout_.final_values[base + e] = 0.0;
        if (rollout_.truncated[base + e] && !rollout_.terminated[base + e]) {
          // Bootstrap from the final observation, normalised with the current statistics.
          const std::span<const float> f = venv_.final_obs(e);
          if (normalizer_.has_value()) {
            normalizer_->Normalize(f, final_norm);
          } else {
            std::copy(f.begin(), f.end(), final_norm.begin());
          }
          critic_.Forward(Eigen::Map<const Eigen::MatrixXf>(final_norm.data(), d_, 1),
                          &final_value);
          rollout_.final_values[base + e] = final_value(0, 0);
        }
      }
    }
    return true;
  }

  // The epochs over the rollout; nullopt as soon as `cancel` (may be null) is set, checked before
  // every minibatch (the networks are then part-updated: the run ends).
  std::optional<TrainProgress> Update(double progress_remaining, const util::CancelToken* cancel) {
    const Eigen::Map<const Eigen::MatrixXf> x(current_obs_.data(), d_, n_);
    Eigen::MatrixXf last;
    critic_.Forward(x, &last);
    std::vector<double> last_values(n_);
    for (int e = 0; e < n_; ++e) last_values[e] = last(0, e);
    const GaeOutputs gae = rollout_.Advantages(last_values, c_.gamma, c_.gae_lambda);
    TrainProgress p;
    p.learning_rate = c_.learning_rate * (c_.linear_lr ? progress_remaining : 1.0);
    p.clip_range = c_.clip_range * (c_.linear_clip ? progress_remaining : 1.0);
    const PpoLossCoefficients coef{p.clip_range, c_.vf_coef, c_.ent_coef};
    const double lr = p.learning_rate;
    const bool done = ForEachMinibatch(
        rollout_, gae, c_, rng_, cancel,
        [&](const Minibatch& mb) { return derived().UpdateMinibatch(mb, coef, lr); }, &p);
    if (!done) return std::nullopt;
    return p;
  }

  // The model as it is now, with the reward scale its critic learnt under.
  Teacher Snapshot() const {
    Teacher t = derived().MakeTeacher(actor_, critic_, extra_params_, normalizer_);
    if (reward_normalizer_.has_value()) t.set_reward_scale(reward_normalizer_->Scale());
    return t;
  }

  // Networks, extra parameters and optimisers, in the checkpoint's order.
  void SaveModel(util::ByteWriter& out) const {
    PutParams(actor_.params(), out);
    if (has_extra_) PutParams(extra_params_, out);
    PutParams(critic_.params(), out);
    PutAdam(actor_opt_, out);
    if (has_extra_) PutAdam(extra_opt_, out);
    PutAdam(critic_opt_, out);
  }

  // Fails the reader on a mismatch.
  void RestoreModel(util::ByteReader& in) {
    GetParams(in, &actor_.params());
    if (has_extra_) GetParams(in, &extra_params_);
    GetParams(in, &critic_.params());
    GetAdam(in, &actor_opt_);
    if (has_extra_) GetAdam(in, &extra_opt_);
    GetAdam(in, &critic_opt_);
  }

  void SaveTeacher(const Teacher& t, util::ByteWriter& out) const {
    PutParams(t.actor().params(), out);
    if (const Eigen::VectorXf* extra = Derived::ExtraOf(t); extra != nullptr) {
      PutParams(*extra, out);
    }
    PutParams(t.critic().params(), out);
    PutObsNormalizer(t.normalizer(), out);
    out.F64(t.reward_scale());
  }

  // A teacher of this run's shapes as SaveTeacher wrote it (the reader fails on a mismatch).
  std::optional<Teacher> ReadTeacher(util::ByteReader& in) const {
    nn::Mlp actor = actor_, critic = critic_;
    Eigen::VectorXf extra = extra_params_;
    std::optional<ObservationNormalizer> normalizer = normalizer_;
    GetParams(in, &actor.params());
    if (has_extra_) GetParams(in, &extra);
    GetParams(in, &critic.params());
    GetObsNormalizer(in, &normalizer);
    const double reward_scale = in.F64();
    Teacher t = derived().MakeTeacher(std::move(actor), std::move(critic), std::move(extra),
                                      std::move(normalizer));
    t.set_reward_scale(reward_scale);
    return t;
  }

  Derived& derived() { return static_cast<Derived&>(*this); }
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
  int64_t PerRollout() const { return static_cast<int64_t>(c_.n_steps) * n_; }
  int64_t Iterations() const { return (c_.total_timesteps + PerRollout() - 1) / PerRollout(); }
  // Wall time of this run and its predecessors.
  double Seconds() const {
    return prior_seconds_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Where the run stands; a checkpoint holds all of it.
  EpisodeBook book_;
  std::vector<TrainProgress> curve_;
  std::vector<CheckpointEval> evals_;
  std::optional<Teacher> best_;  // the selected policy so far
  double best_return_ = -std::numeric_limits<double>::infinity();
  int64_t next_eval_ = 0;
  int64_t selected_timesteps_ = 0;
  int64_t iterations_done_ = 0;
  int64_t timesteps_ = 0;
  bool restored_ = false;
  double prior_seconds_ = 0.0;  // wall time of earlier runs (a resumed one's predecessors)
  ResumeInfo resume_;
  bool has_extra_ = false;
  nn::MlpCache<float> critic_cache_;
  Eigen::MatrixXf critic_out_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Makes a trainer with `make`, restores checkpointing->resume_from into it when given (a fresh
// one when that fails, the error reported), tells on_resume, and runs it.
template <typename Trainer>
absl::StatusOr<typename Trainer::Result> RunResumable(
    const std::function<absl::StatusOr<std::unique_ptr<Trainer>>()>& make,
    const std::function<void(const TrainProgress&)>& on_progress, const util::CancelToken* cancel,
    const TrainCheckpointing* checkpointing) {
  absl::StatusOr<std::unique_ptr<Trainer>> trainer = make();
  if (!trainer.ok()) return trainer.status();
  const bool resume = checkpointing != nullptr && !checkpointing->resume_from.empty();
  absl::Status resume_error;
  if (resume) {
    resume_error = (*trainer)->Restore(checkpointing->resume_from);
    if (!resume_error.ok()) {
      trainer = make();
      if (!trainer.ok()) return trainer.status();
    }
    if (checkpointing->on_resume) {
      ResumeInfo info;
      info.resume_error = resume_error;
      info.resumed_timesteps = (*trainer)->resumed_timesteps();
      checkpointing->on_resume(info);
    }
  }
  absl::StatusOr<typename Trainer::Result> result =
      (*trainer)->Run(on_progress, cancel, checkpointing);
  if (result.ok()) result->resume.resume_error = resume_error;
  return result;
}

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_RUN_H_
