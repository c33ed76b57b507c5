#include "core/rl/gaussian_ppo_trainer.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>

#include "core/envs/vector_env.h"
#include "core/eval/evaluate_continuous.h"
#include "core/nn/adam.h"
#include "core/rl/gae.h"
#include "core/rl/gaussian.h"
#include "core/rl/gaussian_ppo_loss.h"
#include "core/rl/ppo_run.h"
#include "core/util/byte_codec.h"

namespace xrl::rl {
namespace {

// Everything one rollout stores, indexed [t * num_envs + e]; observations and actions are columns.
struct GaussianRollout {
  Eigen::MatrixXf obs;      // obs_dim x (T*N), normalised as the networks saw them
  Eigen::MatrixXf actions;  // action_dim x (T*N), as sampled (unclipped)
  std::vector<float> log_probs;
  std::vector<double> values;
  std::vector<double> rewards;  // normalised when normalize_reward
  std::vector<unsigned char> terminated;
  std::vector<unsigned char> truncated;
  std::vector<double> final_values;  // V(final obs) where truncated

  GaussianRollout(int obs_dim, int action_dim, int size)
      : obs(obs_dim, size),
        actions(action_dim, size),
        log_probs(size),
        values(size),
        rewards(size),
        terminated(size),
        truncated(size),
        final_values(size) {}
};

class GaussianTrainer final : public PpoRun<GaussianTrainer, GaussianPpoTeacher> {
 public:
  static constexpr std::string_view kCheckpointKind = "gaussian_ppo";

  GaussianTrainer(const GaussianPpoConfig& config, envs::VectorEnv venv)
      : PpoRun(config.ppo, std::move(venv)),
        g_(config),
        a_(venv_.action_dim()),
        activation_(c_.activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu),
        actor_(d_, c_.hidden, a_, activation_),
        critic_(d_, c_.hidden, 1, activation_),
        latent_(c_.hidden.back()),
        rollout_(d_, a_, c_.n_steps * n_) {
    if (g_.ortho_init) {
      actor_.InitOrthogonal(rng_, std::sqrt(2.0), 0.01);
      critic_.InitOrthogonal(rng_, std::sqrt(2.0), 1.0);
    } else {
      actor_.InitUniformFanIn(rng_);
      critic_.InitUniformFanIn(rng_);
    }
    log_std_ = Eigen::VectorXf::Constant(g_.use_sde ? latent_ * a_ : a_,
                                         static_cast<float>(g_.log_std_init));
    const nn::AdamConfig adam{0.9, 0.999, c_.adam_epsilon};
    actor_opt_ = nn::Adam(actor_.num_params(), adam);
    log_std_opt_ = nn::Adam(static_cast<int>(log_std_.size()), adam);
    critic_opt_ = nn::Adam(critic_.num_params(), adam);
    const envs::EnvSpec& spec = venv_.spec();
    low_ = spec.action_box.low;
    high_ = spec.action_box.high;
  }

  // PpoRun's interface (see ppo_run.h). gSDE's exploration matrices are drawn afresh at the
  // start of every rollout, so no checkpoint needs them.
  std::string ConfigJson() const { return ToJson(g_).dump(); }

  GaussianPpoTeacher Snapshot() const {
    GaussianPpoTeacher t(g_, actor_, critic_, log_std_, normalizer_);
    if (reward_normalizer_.has_value()) t.set_reward_scale(reward_normalizer_->Scale());
    return t;
  }

  absl::StatusOr<eval::EvalResult> Evaluate(const GaussianPpoTeacher& teacher,
                                            const util::CancelToken* cancel) const {
    return eval::EvaluateContinuous(teacher, {c_.eval_episodes, c_.eval_seed}, cancel);
  }

  void SaveModel(util::ByteWriter& out) const {
    PutParams(actor_.params(), out);
    PutParams(log_std_, out);
    PutParams(critic_.params(), out);
    PutAdam(actor_opt_, out);
    PutAdam(log_std_opt_, out);
    PutAdam(critic_opt_, out);
  }

  void RestoreModel(util::ByteReader& in) {
    GetParams(in, &actor_.params());
    GetParams(in, &log_std_);
    GetParams(in, &critic_.params());
    GetAdam(in, &actor_opt_);
    GetAdam(in, &log_std_opt_);
    GetAdam(in, &critic_opt_);
  }

  void SaveTeacher(const GaussianPpoTeacher& t, util::ByteWriter& out) const {
    PutParams(t.actor().params(), out);
    PutParams(t.log_std(), out);
    PutParams(t.critic().params(), out);
    PutObsNormalizer(t.normalizer(), out);
    out.F64(t.reward_scale());
  }

  std::optional<GaussianPpoTeacher> ReadTeacher(util::ByteReader& in) const {
    nn::Mlp actor = actor_, critic = critic_;
    Eigen::VectorXf log_std = log_std_;
    std::optional<ObservationNormalizer> normalizer = normalizer_;
    GetParams(in, &actor.params());
    GetParams(in, &log_std);
    GetParams(in, &critic.params());
    GetObsNormalizer(in, &normalizer);
    const double reward_scale = in.F64();
    GaussianPpoTeacher t(g_, std::move(actor), std::move(critic), std::move(log_std),
                         std::move(normalizer));
    t.set_reward_scale(reward_scale);
    return t;
  }

  // gSDE: one exploration matrix per environment, E_e = exp(log_std) * N(0, 1) elementwise.
  void ResampleNoise() {
    exploration_.resize(n_);
    for (int e = 0; e < n_; ++e) {
      exploration_[e].resize(latent_, a_);
      for (int k = 0; k < a_; ++k) {
        for (int j = 0; j < latent_; ++j) {
          exploration_[e](j, k) = static_cast<float>(
              std::exp(static_cast<double>(log_std_[k * latent_ + j])) * StandardNormal(rng_));
        }
      }
    }
  }

  // log sigma for the columns of `latent` (gSDE) or the state-independent log std broadcast.
  Eigen::MatrixXf LogSigma(const Eigen::MatrixXf& latent, int cols) const {
    if (!g_.use_sde) return log_std_.replicate(1, cols);
    const Eigen::Map<const Eigen::MatrixXf> log_std(log_std_.data(), latent_, a_);
    return SdeLogSigma(latent, log_std);
  }

  // False as soon as `cancel` (may be null) is set, checked before every step (the rollout is
  // then incomplete: the run ends).
  bool CollectRollout(const util::CancelToken* cancel) {
    std::vector<float> clipped(static_cast<size_t>(n_) * a_);
    std::vector<double> rewards(n_);
    std::vector<unsigned char> ended(n_);
    std::vector<float> final_norm(d_);
    std::vector<float> sample(a_);
    Eigen::MatrixXf mean, values, final_value;
    if (g_.use_sde) ResampleNoise();
    for (int t = 0; t < c_.n_steps; ++t) {
      if (cancel != nullptr && cancel->cancelled()) return false;
      if (g_.use_sde && g_.sde_sample_freq > 0 && t % g_.sde_sample_freq == 0) ResampleNoise();
      const Eigen::Map<const Eigen::MatrixXf> x(current_obs_.data(), d_, n_);
      actor_.Forward(x, &mean, &rollout_cache_);
      critic_.Forward(x, &values);
      const Eigen::MatrixXf& latent = rollout_cache_.inputs.back();
      const Eigen::MatrixXf log_sigma = LogSigma(latent, n_);
      const int base = t * n_;
      rollout_.obs.middleCols(base, n_) = x;
      for (int e = 0; e < n_; ++e) {
        if (g_.use_sde) {
          const Eigen::VectorXf noise = exploration_[e].transpose() * latent.col(e);
          for (int k = 0; k < a_; ++k) sample[k] = mean(k, e) + noise(k);
        } else {
          for (int k = 0; k < a_; ++k) {
            sample[k] = static_cast<float>(
                mean(k, e) + std::exp(static_cast<double>(log_sigma(k, e))) * StandardNormal(rng_));
          }
        }
        for (int k = 0; k < a_; ++k) {
          rollout_.actions(k, base + e) = sample[k];
          clipped[static_cast<size_t>(e) * a_ + k] = std::clamp(sample[k], low_[k], high_[k]);
        }
        rollout_.log_probs[base + e] = static_cast<float>(GaussianLogProb(
            {mean.col(e).data(), size_t(a_)}, {log_sigma.col(e).data(), size_t(a_)}, sample));
        rollout_.values[base + e] = values(0, e);
      }
      venv_.Step(std::span<const float>(clipped));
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
    Eigen::MatrixXf xb, ab, mean, values;
    std::vector<float> old_log_probs, advantages, returns;
    Eigen::VectorXf actor_grad(actor_.num_params()), critic_grad(critic_.num_params());
    Eigen::VectorXf log_std_grad(log_std_.size());
    for (int epoch = 0; epoch < c_.n_epochs; ++epoch) {
      for (int i = size - 1; i > 0; --i) {
        std::swap(order[i], order[rng_.NextUint64() % static_cast<uint64_t>(i + 1)]);
      }
      for (int startb = 0; startb < size; startb += c_.batch_size) {
        if (cancel != nullptr && cancel->cancelled()) return std::nullopt;
        const int b = std::min(c_.batch_size, size - startb);
        xb.resize(d_, b);
        ab.resize(a_, b);
        old_log_probs.resize(b);
        advantages.resize(b);
        returns.resize(b);
        for (int k = 0; k < b; ++k) {
          const int i = order[startb + k];
          xb.col(k) = rollout_.obs.col(i);
          ab.col(k) = rollout_.actions.col(i);
          old_log_probs[k] = rollout_.log_probs[i];
          advantages[k] = static_cast<float>(gae.advantages[i]);
          returns[k] = static_cast<float>(gae.returns[i]);
        }
        if (c_.normalize_advantage && b > 1) {
          double m = 0.0;
          for (float a : advantages) m += a;
          m /= b;
          double var = 0.0;
          for (float a : advantages) var += (a - m) * (a - m);
          const double sd = std::sqrt(var / (b - 1));
          for (float& a : advantages) a = static_cast<float>((a - m) / (sd + 1e-8));
        }
        actor_.Forward(xb, &mean, &actor_cache_);
        const Eigen::MatrixXf latent = actor_cache_.inputs.back();  // gSDE: a constant
        const Eigen::MatrixXf log_sigma = LogSigma(latent, b);
        const GaussianPolicyLossResult loss =
            GaussianPolicyLoss(mean, log_sigma, ab, old_log_probs, advantages, coef);
        if (g_.use_sde) {
          const Eigen::Map<const Eigen::MatrixXf> log_std(log_std_.data(), latent_, a_);
          const Eigen::MatrixXf g = SdeLogStdGradient(latent, log_std, log_sigma, loss.d_log_sigma);
          log_std_grad = Eigen::Map<const Eigen::VectorXf>(g.data(), g.size());
        } else {
          log_std_grad = loss.d_log_sigma.rowwise().sum();
        }
        actor_grad.setZero();
        actor_.Backward(actor_cache_, loss.d_mean, &actor_grad);
        PpoLossResult<float> value_loss;
        critic_.Forward(xb, &values, &critic_cache_);
        ValueLoss<float>(values, returns, coef, &value_loss);
        critic_grad.setZero();
        critic_.Backward(critic_cache_, value_loss.d_values, &critic_grad);
        nn::ClipGradNorm({&actor_grad, &log_std_grad, &critic_grad}, c_.max_grad_norm);
        actor_opt_.Step(actor_.params(), actor_grad, p.learning_rate);
        log_std_opt_.Step(log_std_, log_std_grad, p.learning_rate);
        critic_opt_.Step(critic_.params(), critic_grad, p.learning_rate);
        p.policy_loss += loss.policy_loss;
        p.value_loss += value_loss.value_loss;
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
  const GaussianPpoConfig g_;
  const int a_;
  nn::Activation activation_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  const int latent_;  // the actor's last hidden width (gSDE's feature count)
  Eigen::VectorXf log_std_;
  nn::Adam actor_opt_;
  nn::Adam log_std_opt_;
  nn::Adam critic_opt_;
  nn::MlpCache<float> actor_cache_;
  nn::MlpCache<float> critic_cache_;
  nn::MlpCache<float> rollout_cache_;
  std::vector<Eigen::MatrixXf> exploration_;  // gSDE: per environment, latent x action
  std::vector<float> low_;
  std::vector<float> high_;
  GaussianRollout rollout_;
};

}  // namespace

absl::StatusOr<GaussianTrainResult> TrainGaussianPpo(
    const GaussianPpoConfig& config, const std::function<void(const TrainProgress&)>& on_progress,
    const util::CancelToken* cancel, const TrainCheckpointing* checkpointing) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  return RunResumable<GaussianTrainer>(
      [&]() -> absl::StatusOr<std::unique_ptr<GaussianTrainer>> {
        absl::StatusOr<envs::VectorEnv> venv =
            envs::VectorEnv::Create(config.ppo.env_id, config.ppo.num_envs);
        if (!venv.ok()) return venv.status();
        return std::make_unique<GaussianTrainer>(config, *std::move(venv));
      },
      on_progress, cancel, checkpointing);
}

}  // namespace xrl::rl
