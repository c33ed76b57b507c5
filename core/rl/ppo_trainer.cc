#include "core/rl/ppo_trainer.h"

#include <algorithm>
#include <cmath>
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
#include "core/rl/ppo_run.h"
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

class Trainer final : public PpoRun<Trainer, PpoTeacher> {
 public:
  static constexpr std::string_view kCheckpointKind = "ppo";

  Trainer(const PpoConfig& config, envs::VectorEnv venv)
      : PpoRun(config, std::move(venv)),
        activation_(config.activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu),
        actor_(d_, config.hidden, venv_.spec().num_actions(), activation_),
        critic_(d_, config.hidden, 1, activation_),
        rollout_(d_, config.n_steps * n_) {
    actor_.InitOrthogonal(rng_, std::sqrt(2.0), 0.01);
    critic_.InitOrthogonal(rng_, std::sqrt(2.0), 1.0);
    const nn::AdamConfig adam{0.9, 0.999, config.adam_epsilon};
    actor_opt_ = nn::Adam(actor_.num_params(), adam);
    critic_opt_ = nn::Adam(critic_.num_params(), adam);
    if (config.threads == 2) helper_ = std::make_unique<util::HelperThread>();
  }

  // PpoRun's interface (see ppo_run.h).
  std::string ConfigJson() const { return ToJson(c_).dump(); }

  // The model as it is now, with the reward scale its critic learnt under.
  PpoTeacher Snapshot() const {
    PpoTeacher t(c_, actor_, critic_, normalizer_);
    if (reward_normalizer_.has_value()) t.set_reward_scale(reward_normalizer_->Scale());
    return t;
  }

  absl::StatusOr<eval::EvalResult> Evaluate(const PpoTeacher& teacher,
                                            const util::CancelToken* cancel) const {
    return eval::Evaluate(teacher, {c_.eval_episodes, c_.eval_seed}, cancel);
  }

  void SaveModel(util::ByteWriter& out) const {
    PutParams(actor_.params(), out);
    PutParams(critic_.params(), out);
    PutAdam(actor_opt_, out);
    PutAdam(critic_opt_, out);
  }

  void RestoreModel(util::ByteReader& in) {
    GetParams(in, &actor_.params());
    GetParams(in, &critic_.params());
    GetAdam(in, &actor_opt_);
    GetAdam(in, &critic_opt_);
  }

  void SaveTeacher(const PpoTeacher& t, util::ByteWriter& out) const {
    PutParams(t.actor().params(), out);
    PutParams(t.critic().params(), out);
    PutObsNormalizer(t.normalizer(), out);
    out.F64(t.reward_scale());
  }

  std::optional<PpoTeacher> ReadTeacher(util::ByteReader& in) const {
    nn::Mlp actor = actor_, critic = critic_;
    std::optional<ObservationNormalizer> normalizer = normalizer_;
    GetParams(in, &actor.params());
    GetParams(in, &critic.params());
    GetObsNormalizer(in, &normalizer);
    const double reward_scale = in.F64();
    PpoTeacher t(c_, std::move(actor), std::move(critic), std::move(normalizer));
    t.set_reward_scale(reward_scale);
    return t;
  }

  // False as soon as `cancel` (may be null) is set, checked before every step (the rollout is
  // then incomplete: the run ends).
  bool CollectRollout(const util::CancelToken* cancel) {
    std::vector<int> actions(n_);
    std::vector<double> rewards(n_);
    std::vector<unsigned char> ended(n_);
    std::vector<float> final_norm(d_);
    Eigen::MatrixXf logits, values, final_value;
    for (int t = 0; t < c_.n_steps; ++t) {
      if (cancel != nullptr && cancel->cancelled()) return false;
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
        if (cancel != nullptr && cancel->cancelled()) return std::nullopt;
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

 private:
  nn::Activation activation_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  nn::Adam actor_opt_;
  nn::Adam critic_opt_;
  nn::MlpCache<float> actor_cache_;
  nn::MlpCache<float> critic_cache_;
  std::unique_ptr<util::HelperThread> helper_;  // set when config.threads == 2
  Rollout rollout_;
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
  return RunResumable<Trainer>(
      [&]() -> absl::StatusOr<std::unique_ptr<Trainer>> {
        absl::StatusOr<envs::VectorEnv> venv =
            envs::VectorEnv::Create(config.env_id, config.num_envs);
        if (!venv.ok()) return venv.status();
        return std::make_unique<Trainer>(config, *std::move(venv));
      },
      on_progress, cancel, checkpointing);
}

}  // namespace xrl::rl
