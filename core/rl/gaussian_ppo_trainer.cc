#include "core/rl/gaussian_ppo_trainer.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/envs/vector_env.h"
#include "core/eval/evaluate.h"
#include "core/rl/gaussian.h"
#include "core/rl/gaussian_ppo_loss.h"
#include "core/rl/ppo_run.h"

namespace xrl::rl {
namespace {

// The Gaussian policy's part of PPO (see ppo_run.h for the rest): actions sampled from
// N(mean, sigma) with the log std (or gSDE's weights) as the run's extra parameters,
// GaussianPolicyLoss for their gradient.
class GaussianTrainer final : public PpoRun<GaussianTrainer, GaussianPpoTeacher> {
 public:
  static constexpr std::string_view kCheckpointKind = "gaussian_ppo";

  GaussianTrainer(const GaussianPpoConfig& config, envs::VectorEnv venv)
      : PpoRun(config.ppo, std::move(venv), config.ortho_init),
        g_(config),
        a_(venv_.action_dim()),
        latent_(c_.hidden.back()),
        actions_(a_, c_.n_steps * n_),
        low_(venv_.spec().action_box.low),
        high_(venv_.spec().action_box.high) {
    SetExtraParams(Eigen::VectorXf::Constant(g_.use_sde ? latent_ * a_ : a_,
                                             static_cast<float>(g_.log_std_init)));
  }

  // PpoRun's interface (see ppo_run.h). gSDE's exploration matrices are drawn afresh at the
  // start of every rollout, so no checkpoint needs them.
  std::string ConfigJson() const { return ToJson(g_).dump(); }
  static int PolicyOutputs(const envs::VectorEnv& venv) { return venv.action_dim(); }

  GaussianPpoTeacher MakeTeacher(nn::Mlp actor, nn::Mlp critic, Eigen::VectorXf log_std,
                                 std::optional<ObservationNormalizer> normalizer) const {
    return GaussianPpoTeacher(g_, std::move(actor), std::move(critic), std::move(log_std),
                              std::move(normalizer));
  }
  static const Eigen::VectorXf* ExtraOf(const GaussianPpoTeacher& t) { return &t.log_std(); }

  absl::StatusOr<eval::EvalResult> Evaluate(const GaussianPpoTeacher& teacher,
                                            const util::CancelToken* cancel) const {
    return eval::Evaluate(teacher, {c_.eval_episodes, c_.eval_seed}, cancel);
  }

  void BeginRollout() {
    if (g_.use_sde) ResampleNoise();
  }

  void SampleAndStep(int t, const Eigen::Map<const Eigen::MatrixXf>& x, int base) {
    if (g_.use_sde && g_.sde_sample_freq > 0 && t % g_.sde_sample_freq == 0) ResampleNoise();
    clipped_.resize(static_cast<size_t>(n_) * a_);
    sample_.resize(a_);
    actor_.Forward(x, &mean_, &rollout_cache_);
    const Eigen::MatrixXf& latent = rollout_cache_.inputs.back();
    const Eigen::MatrixXf log_sigma = LogSigma(latent, n_);
    for (int e = 0; e < n_; ++e) {
      if (g_.use_sde) {
        const Eigen::VectorXf noise = exploration_[e].transpose() * latent.col(e);
        for (int k = 0; k < a_; ++k) sample_[k] = mean_(k, e) + noise(k);
      } else {
        for (int k = 0; k < a_; ++k) {
          sample_[k] = static_cast<float>(
              mean_(k, e) + std::exp(static_cast<double>(log_sigma(k, e))) * StandardNormal(rng_));
        }
      }
      for (int k = 0; k < a_; ++k) {
        actions_(k, base + e) = sample_[k];
        clipped_[static_cast<size_t>(e) * a_ + k] = std::clamp(sample_[k], low_[k], high_[k]);
      }
      rollout_.log_probs[base + e] = static_cast<float>(GaussianLogProb(
          {mean_.col(e).data(), size_t(a_)}, {log_sigma.col(e).data(), size_t(a_)}, sample_));
    }
    venv_.Step(std::span<const float>(clipped_));
  }

  MinibatchLosses UpdateMinibatch(const Minibatch& mb, const PpoLossCoefficients& coef, double lr) {
    ab_.resize(a_, mb.size());
    for (int k = 0; k < mb.size(); ++k) ab_.col(k) = actions_.col(mb.indices[k]);
    actor_.Forward(mb.obs, &mean_, &actor_cache_);
    const Eigen::MatrixXf latent = actor_cache_.inputs.back();  // gSDE: a constant
    const Eigen::MatrixXf log_sigma = LogSigma(latent, mb.size());
    const GaussianPolicyLossResult loss =
        GaussianPolicyLoss(mean_, log_sigma, ab_, mb.old_log_probs, mb.advantages, coef);
    if (g_.use_sde) {
      const Eigen::Map<const Eigen::MatrixXf> log_std(extra_params_.data(), latent_, a_);
      const Eigen::MatrixXf g = SdeLogStdGradient(latent, log_std, log_sigma, loss.d_log_sigma);
      extra_grad_ = Eigen::Map<const Eigen::VectorXf>(g.data(), g.size());
    } else {
      extra_grad_ = loss.d_log_sigma.rowwise().sum();
    }
    actor_grad_.setZero();
    actor_.Backward(actor_cache_, loss.d_mean, &actor_grad_);
    PpoLossResult<float> value_loss;
    CriticGradient(mb, coef, &value_loss);
    ApplyGradients(lr);
    return {loss.policy_loss, value_loss.value_loss, loss.entropy, loss.approx_kl,
            loss.clip_fraction};
  }

 private:
  // gSDE: one exploration matrix per environment, E_e = exp(log_std) * N(0, 1) elementwise.
  void ResampleNoise() {
    exploration_.resize(n_);
    for (int e = 0; e < n_; ++e) {
      exploration_[e].resize(latent_, a_);
      for (int k = 0; k < a_; ++k) {
        for (int j = 0; j < latent_; ++j) {
          exploration_[e](j, k) = static_cast<float>(
              std::exp(static_cast<double>(extra_params_[k * latent_ + j])) * StandardNormal(rng_));
        }
      }
    }
  }

  // log sigma for the columns of `latent` (gSDE) or the state-independent log std broadcast.
  Eigen::MatrixXf LogSigma(const Eigen::MatrixXf& latent, int cols) const {
    if (!g_.use_sde) return extra_params_.replicate(1, cols);
    const Eigen::Map<const Eigen::MatrixXf> log_std(extra_params_.data(), latent_, a_);
    return SdeLogSigma(latent, log_std);
  }

  const GaussianPpoConfig g_;
  const int a_;
  const int latent_;         // the actor's last hidden width (gSDE's feature count)
  Eigen::MatrixXf actions_;  // action_dim x (T*N), as sampled (unclipped)
  const std::vector<float> low_;
  const std::vector<float> high_;
  nn::MlpCache<float> rollout_cache_;
  std::vector<Eigen::MatrixXf> exploration_;  // gSDE: per environment, latent x action
  std::vector<float> clipped_;                // one step's actions, clipped to the box
  std::vector<float> sample_;
  Eigen::MatrixXf mean_;
  Eigen::MatrixXf ab_;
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
