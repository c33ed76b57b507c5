#include "core/rl/ppo_trainer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <numeric>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/envs/vector_env.h"
#include "core/eval/evaluate.h"
#include "core/nn/adam.h"
#include "core/rl/categorical.h"
#include "core/rl/gae.h"
#include "core/rl/ppo_loss.h"
#include "core/util/byte_codec.h"
#include "core/util/helper_thread.h"

namespace xrl::rl {
namespace {

// Everything one rollout stores, indexed [t * num_envs + e]; observations are columns.
struct Rollout {
  Eigen::MatrixXf obs;  // obs_dim x (T*N), normalised as the networks saw them
  std::vector<int> actions;
  std::vector<float> log_probs;
  std::vector<double> values;
  std::vector<double> rewards;  // normalised when normalize_reward
  std::vector<unsigned char> terminated;
  std::vector<unsigned char> truncated;
  std::vector<double> final_values;  // V(final obs) where truncated

  Rollout(int obs_dim, int size)
      : obs(obs_dim, size),
        actions(size),
        log_probs(size),
        values(size),
        rewards(size),
        terminated(size),
        truncated(size),
        final_values(size) {}
};

constexpr std::string_view kCheckpointKind = "ppo";

class Trainer {
 public:
  Trainer(const PpoConfig& config, envs::VectorEnv venv)
      : c_(config),
        venv_(std::move(venv)),
        n_(venv_.num_envs()),
        d_(venv_.obs_dim()),
        rng_(config.seed),
        activation_(config.activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu),
        actor_(d_, config.hidden, venv_.spec().num_actions(), activation_),
        critic_(d_, config.hidden, 1, activation_),
        rollout_(d_, config.n_steps * n_),
        current_obs_(static_cast<size_t>(n_) * d_),
        result_{PpoTeacher(c_, actor_, critic_, normalizer_), {}, {}, 0, 0.0, {}} {
    book_.episode_return.assign(n_, 0.0);
    book_.episode_length.assign(n_, 0);
    actor_.InitOrthogonal(rng_, std::sqrt(2.0), 0.01);
    critic_.InitOrthogonal(rng_, std::sqrt(2.0), 1.0);
    const nn::AdamConfig adam{0.9, 0.999, config.adam_epsilon};
    actor_opt_ = nn::Adam(actor_.num_params(), adam);
    critic_opt_ = nn::Adam(critic_.num_params(), adam);
    if (config.normalize_obs) normalizer_.emplace(d_, config.clip_obs);
    if (config.normalize_reward) reward_normalizer_.emplace(n_, config.gamma, config.clip_reward);
    if (config.threads == 2) helper_ = std::make_unique<util::HelperThread>();
    next_eval_ = c_.eval_interval;
  }

  // The model as it is now, with the reward scale its critic learnt under.
  PpoTeacher Snapshot() const {
    PpoTeacher t(c_, actor_, critic_, normalizer_);
    if (reward_normalizer_.has_value()) t.set_reward_scale(reward_normalizer_->Scale());
    return t;
  }

  int64_t resumed_timesteps() const { return result_.resume.resumed_timesteps; }

  // Continues training from where it stands (the start, or a restored checkpoint) to the end.
  absl::StatusOr<TrainResult> Run(const std::function<void(const TrainProgress&)>& on_progress,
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
      CollectRollout();
      timesteps_ += per_rollout;
      const double remaining =
          std::max(0.0, 1.0 - static_cast<double>(timesteps_) / c_.total_timesteps);
      TrainProgress p = Update(remaining);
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
      result_.curve.push_back(p);
      if (on_progress) on_progress(p);
      if (c_.eval_interval > 0 && (timesteps_ >= next_eval_ || it == iterations)) {
        while (next_eval_ <= timesteps_) next_eval_ += c_.eval_interval;
        PpoTeacher snapshot = Snapshot();
        absl::StatusOr<eval::EvalResult> e =
            eval::Evaluate(snapshot, {c_.eval_episodes, c_.eval_seed}, cancel);
        if (!e.ok()) return e.status();
        result_.checkpoints.push_back({timesteps_, e->mean});
        if (e->mean >= best_return_) {
          best_return_ = e->mean;
          result_.teacher = std::move(snapshot);
          result_.selected_timesteps = timesteps_;
        }
      }
      iterations_done_ = it;
      if (checkpointing != nullptr && checkpointing->save && checkpointing->due &&
          it < iterations && checkpointing->due()) {
        if (absl::Status s = checkpointing->save(Checkpoint()); !s.ok()) return s;
        ++result_.resume.saved;
      }
    }
    if (c_.eval_interval == 0) {
      result_.teacher = Snapshot();
      result_.selected_timesteps = timesteps_;
    }
    result_.wall_seconds = Seconds();
    return std::move(result_);
  }

  // Everything the rest of the run depends on, between two iterations (see train_checkpoint.h).
  std::string Checkpoint() const {
    util::ByteWriter out;
    PutHeader(kCheckpointKind, ToJson(c_).dump(), out);
    out.I64(iterations_done_);
    out.I64(timesteps_);
    for (uint64_t word : rng_.RawState()) out.U64(word);
    PutParams(actor_.params(), out);
    PutParams(critic_.params(), out);
    PutAdam(actor_opt_, out);
    PutAdam(critic_opt_, out);
    PutObsNormalizer(normalizer_, out);
    PutRewardNormalizer(reward_normalizer_, out);
    venv_.Save(out);
    out.F32s(current_obs_);
    PutEpisodes(book_, out);
    PutCurve(result_.curve, out);
    PutEvals(result_.checkpoints, out);
    out.F64(best_return_);
    out.I64(next_eval_);
    out.I64(result_.selected_timesteps);
    const bool has_best = !result_.checkpoints.empty();
    out.U8(has_best ? 1 : 0);
    if (has_best) {
      PutParams(result_.teacher.actor().params(), out);
      PutParams(result_.teacher.critic().params(), out);
      PutObsNormalizer(result_.teacher.normalizer(), out);
      out.F64(result_.teacher.reward_scale());
    }
    out.F64(Seconds());
    return out.Take();
  }

  // Takes a Checkpoint() of the same configuration. On error this trainer is in an unspecified
  // state: make a new one.
  absl::Status Restore(std::string_view bytes) {
    util::ByteReader in(bytes, "training checkpoint");
    if (absl::Status s = CheckHeader(kCheckpointKind, ToJson(c_).dump(), in); !s.ok()) return s;
    iterations_done_ = in.I64();
    timesteps_ = in.I64();
    std::array<uint64_t, 4> raw{};
    for (uint64_t& word : raw) word = in.U64();
    GetParams(in, &actor_.params());
    GetParams(in, &critic_.params());
    GetAdam(in, &actor_opt_);
    GetAdam(in, &critic_opt_);
    GetObsNormalizer(in, &normalizer_);
    GetRewardNormalizer(in, &reward_normalizer_);
    if (in.ok()) {
      if (absl::Status s = venv_.Restore(in); !s.ok()) return s;
    }
    in.F32sInto(current_obs_);
    GetEpisodes(in, &book_);
    result_.curve = GetCurve(in);
    result_.checkpoints = GetEvals(in);
    best_return_ = in.F64();
    next_eval_ = in.I64();
    result_.selected_timesteps = in.I64();
    if (in.U8() != 0) {
      nn::Mlp actor = actor_, critic = critic_;
      std::optional<ObservationNormalizer> normalizer = normalizer_;
      GetParams(in, &actor.params());
      GetParams(in, &critic.params());
      GetObsNormalizer(in, &normalizer);
      const double reward_scale = in.F64();
      result_.teacher = PpoTeacher(c_, std::move(actor), std::move(critic), std::move(normalizer));
      result_.teacher.set_reward_scale(reward_scale);
    }
    prior_seconds_ = in.F64();
    if (absl::Status s = in.status(/*require_end=*/true); !s.ok()) return s;
    const std::optional<random::Pcg64> rng = random::Pcg64::FromRawState(raw);
    if (!rng.has_value() || iterations_done_ < 1 || iterations_done_ > Iterations() ||
        timesteps_ != iterations_done_ * PerRollout() ||
        static_cast<int64_t>(result_.curve.size()) != iterations_done_) {
      return absl::DataLossError("training checkpoint: inconsistent progress or generator");
    }
    rng_ = *rng;
    restored_ = true;
    result_.resume.resumed_timesteps = timesteps_;
    return absl::OkStatus();
  }

 private:
  // Takes the vector's current observations: updates the normaliser (VecNormalize does so on
  // every reset and step) and stores the normalised copy in current_obs_.
  int64_t PerRollout() const { return static_cast<int64_t>(c_.n_steps) * n_; }
  int64_t Iterations() const { return (c_.total_timesteps + PerRollout() - 1) / PerRollout(); }
  // Wall time of this run and its predecessors.
  double Seconds() const {
    return prior_seconds_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  void ObserveAfterStep() {
    const std::span<const float> raw = venv_.observations();
    if (normalizer_.has_value()) {
      normalizer_->Update(raw, n_);
      normalizer_->Normalize(raw, current_obs_);
    } else {
      std::copy(raw.begin(), raw.end(), current_obs_.begin());
    }
  }

  void CollectRollout() {
    std::vector<int> actions(n_);
    std::vector<double> rewards(n_);
    std::vector<unsigned char> ended(n_);
    std::vector<float> final_norm(d_);
    Eigen::MatrixXf logits, values, final_value;
    for (int t = 0; t < c_.n_steps; ++t) {
      const Eigen::Map<const Eigen::MatrixXf> x(current_obs_.data(), d_, n_);
      actor_.Forward(x, &logits);
      critic_.Forward(x, &values);
      const Eigen::MatrixXf log_p = LogSoftmax<float>(logits);
      const int base = t * n_;
      rollout_.obs.middleCols(base, n_) = x;
      for (int e = 0; e < n_; ++e) {
        const int a = SampleFromLogits({logits.col(e).data(), size_t(logits.rows())}, rng_);
        actions[e] = a;
        rollout_.actions[base + e] = a;
        rollout_.log_probs[base + e] = log_p(a, e);
        rollout_.values[base + e] = values(0, e);
      }
      venv_.Step(actions);
      for (int e = 0; e < n_; ++e) {
        const envs::StepResult& r = venv_.result(e);
        rewards[e] = r.reward;
        ended[e] = r.terminated || r.truncated;
        rollout_.terminated[base + e] = r.terminated;
        rollout_.truncated[base + e] = r.truncated;
        book_.episode_return[e] += r.reward;
        ++book_.episode_length[e];
        if (ended[e]) {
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
  }

  TrainProgress Update(double progress_remaining) {
    const Eigen::Map<const Eigen::MatrixXf> x(current_obs_.data(), d_, n_);
    Eigen::MatrixXf last;
    critic_.Forward(x, &last);
    std::vector<double> last_values(n_);
    for (int e = 0; e < n_; ++e) last_values[e] = last(0, e);
    GaeInputs in;
    in.num_steps = c_.n_steps;
    in.num_envs = n_;
    in.rewards = rollout_.rewards;
    in.values = rollout_.values;
    in.terminated = rollout_.terminated;
    in.truncated = rollout_.truncated;
    in.final_values = rollout_.final_values;
    in.last_values = last_values;
    in.gamma = c_.gamma;
    in.lambda = c_.gae_lambda;
    const GaeOutputs gae = ComputeGae(in);

    TrainProgress p;
    p.learning_rate = c_.learning_rate * (c_.linear_lr ? progress_remaining : 1.0);
    p.clip_range = c_.clip_range * (c_.linear_clip ? progress_remaining : 1.0);
    const PpoLossCoefficients coef{p.clip_range, c_.vf_coef, c_.ent_coef};
    const int size = c_.n_steps * n_;
    std::vector<int> order(size);
    std::iota(order.begin(), order.end(), 0);
    int batches = 0;
    Eigen::MatrixXf xb, logits, values;
    std::vector<int> actions;
    std::vector<float> old_log_probs, advantages, returns;
    Eigen::VectorXf actor_grad(actor_.num_params()), critic_grad(critic_.num_params());
    for (int epoch = 0; epoch < c_.n_epochs; ++epoch) {
      // Fisher-Yates with the trainer's generator.
      for (int i = size - 1; i > 0; --i) {
        std::swap(order[i], order[rng_.NextUint64() % static_cast<uint64_t>(i + 1)]);
      }
      for (int startb = 0; startb < size; startb += c_.batch_size) {
        const int b = std::min(c_.batch_size, size - startb);
        xb.resize(d_, b);
        actions.resize(b);
        old_log_probs.resize(b);
        advantages.resize(b);
        returns.resize(b);
        for (int k = 0; k < b; ++k) {
          const int i = order[startb + k];
          xb.col(k) = rollout_.obs.col(i);
          actions[k] = rollout_.actions[i];
          old_log_probs[k] = rollout_.log_probs[i];
          advantages[k] = static_cast<float>(gae.advantages[i]);
          returns[k] = static_cast<float>(gae.returns[i]);
        }
        if (c_.normalize_advantage && b > 1) {
          double mean = 0.0;
          for (float a : advantages) mean += a;
          mean /= b;
          double var = 0.0;
          for (float a : advantages) var += (a - mean) * (a - mean);
          const double std = std::sqrt(var / (b - 1));
          for (float& a : advantages) a = static_cast<float>((a - mean) / (std + 1e-8));
        }
        // The actor's and the critic's halves share no data until the global gradient norm; with
        // two threads the critic's half runs on the helper. The arithmetic is the same either way.
        PpoLossResult<float> loss;
        const std::function<void()> actor_part = [&] {
          actor_.Forward(xb, &logits, &actor_cache_);
          PolicyLoss<float>(logits, actions, old_log_probs, advantages, coef, &loss);
          actor_grad.setZero();
          actor_.Backward(actor_cache_, loss.d_logits, &actor_grad);
        };
        const std::function<void()> critic_part = [&] {
          critic_.Forward(xb, &values, &critic_cache_);
          ValueLoss<float>(values, returns, coef, &loss);
          critic_grad.setZero();
          critic_.Backward(critic_cache_, loss.d_values, &critic_grad);
        };
        if (helper_ != nullptr) {
          helper_->Start(&critic_part);
          actor_part();
          helper_->Wait();
        } else {
          actor_part();
          critic_part();
        }
        nn::ClipGradNorm({&actor_grad, &critic_grad}, c_.max_grad_norm);
        actor_opt_.Step(actor_.params(), actor_grad, p.learning_rate);
        critic_opt_.Step(critic_.params(), critic_grad, p.learning_rate);
        p.policy_loss += loss.policy_loss;
        p.value_loss += loss.value_loss;
        p.entropy += loss.entropy;
        p.approx_kl += loss.approx_kl;
        p.clip_fraction += loss.clip_fraction;
        ++batches;
      }
    }
    p.policy_loss /= batches;
    p.value_loss /= batches;
    p.entropy /= batches;
    p.approx_kl /= batches;
    p.clip_fraction /= batches;
    return p;
  }

  const PpoConfig c_;
  envs::VectorEnv venv_;
  const int n_;
  const int d_;
  random::Pcg64 rng_;
  nn::Activation activation_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  nn::Adam actor_opt_;
  nn::Adam critic_opt_;
  nn::MlpCache<float> actor_cache_;
  nn::MlpCache<float> critic_cache_;
  std::optional<ObservationNormalizer> normalizer_;
  std::optional<RewardNormalizer> reward_normalizer_;
  std::unique_ptr<util::HelperThread> helper_;  // set when config.threads == 2
  Rollout rollout_;
  std::vector<float> current_obs_;  // row-major n x d == column-major d x n
  EpisodeBook book_;
  // Where the run stands; a checkpoint holds all of it.
  TrainResult result_;
  double best_return_ = -std::numeric_limits<double>::infinity();
  int64_t next_eval_ = 0;
  int64_t iterations_done_ = 0;
  int64_t timesteps_ = 0;
  bool restored_ = false;
  double prior_seconds_ = 0.0;  // wall time of earlier runs (a resumed one's predecessors)
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

absl::StatusOr<TrainResult> TrainPpo(const PpoConfig& config,
                                     const std::function<void(const TrainProgress&)>& on_progress,
                                     const util::CancelToken* cancel,
                                     const TrainCheckpointing* checkpointing) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if ((*envs::FindEnv(config.env_id))->continuous_actions()) {  // found: Validate checked it
    return absl::InvalidArgumentError(absl::StrCat(
        "env_id: ", config.env_id, " has continuous actions: train it with TrainGaussianPpo"));
  }
  const auto make = [&]() -> absl::StatusOr<std::unique_ptr<Trainer>> {
    absl::StatusOr<envs::VectorEnv> venv = envs::VectorEnv::Create(config.env_id, config.num_envs);
    if (!venv.ok()) return venv.status();
    return std::make_unique<Trainer>(config, *std::move(venv));
  };
  absl::StatusOr<std::unique_ptr<Trainer>> trainer = make();
  if (!trainer.ok()) return trainer.status();
  absl::Status resume_error;
  if (checkpointing != nullptr && !checkpointing->resume_from.empty()) {
    resume_error = (*trainer)->Restore(checkpointing->resume_from);
    if (!resume_error.ok()) {
      trainer = make();
      if (!trainer.ok()) return trainer.status();
    }
  }
  if (checkpointing != nullptr && !checkpointing->resume_from.empty() &&
      checkpointing->on_resume) {
    ResumeInfo info;
    info.resume_error = resume_error;
    if (resume_error.ok()) info.resumed_timesteps = (*trainer)->resumed_timesteps();
    checkpointing->on_resume(info);
  }
  absl::StatusOr<TrainResult> result = (*trainer)->Run(on_progress, cancel, checkpointing);
  if (result.ok()) result->resume.resume_error = resume_error;
  return result;
}

}  // namespace xrl::rl
