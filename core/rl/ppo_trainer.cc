#include "core/rl/ppo_trainer.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/envs/vector_env.h"
#include "core/eval/evaluate.h"
#include "core/rl/categorical.h"
#include "core/rl/ppo_loss.h"
#include "core/rl/ppo_run.h"
#include "core/util/helper_thread.h"

namespace xrl::rl {
namespace {

// The categorical policy's part of PPO (see ppo_run.h for the rest): actions sampled from the
// softmax of the actor's logits, PolicyLoss for their gradient.
class Trainer final : public PpoRun<Trainer, PpoTeacher> {
 public:
  static constexpr std::string_view kCheckpointKind = "ppo";

  Trainer(const PpoConfig& config, envs::VectorEnv venv)
      : PpoRun(config, std::move(venv), /*ortho_init=*/true),
        actions_(static_cast<size_t>(config.n_steps) * n_),
        step_actions_(n_) {
    if (config.threads == 2) helper_ = std::make_unique<util::HelperThread>();
  }

  // PpoRun's interface (see ppo_run.h).
  std::string ConfigJson() const { return ToJson(c_).dump(); }
  static int PolicyOutputs(const envs::VectorEnv& venv) { return venv.spec().num_actions(); }

  PpoTeacher MakeTeacher(nn::Mlp actor, nn::Mlp critic, Eigen::VectorXf /*extra: none*/,
                         std::optional<ObservationNormalizer> normalizer) const {
    return PpoTeacher(c_, std::move(actor), std::move(critic), std::move(normalizer));
  }
  static const Eigen::VectorXf* ExtraOf(const PpoTeacher&) { return nullptr; }

  absl::StatusOr<eval::EvalResult> Evaluate(const PpoTeacher& teacher,
                                            const util::CancelToken* cancel) const {
    return eval::Evaluate(teacher, {c_.eval_episodes, c_.eval_seed}, cancel);
  }

  void BeginRollout() {}

  void SampleAndStep(int /*t*/, const Eigen::Map<const Eigen::MatrixXf>& x, int base) {
    actor_.Forward(x, &logits_);
    const Eigen::MatrixXf log_p = LogSoftmax<float>(logits_);
    for (int e = 0; e < n_; ++e) {
      const int a = SampleFromLogits({logits_.col(e).data(), size_t(logits_.rows())}, rng_);
      step_actions_[e] = a;
      actions_[base + e] = a;
      rollout_.log_probs[base + e] = log_p(a, e);
    }
    venv_.Step(step_actions_);
  }

  MinibatchLosses UpdateMinibatch(const Minibatch& mb, const PpoLossCoefficients& coef, double lr) {
    mb_actions_.resize(mb.size());
    for (int k = 0; k < mb.size(); ++k) mb_actions_[k] = actions_[mb.indices[k]];
    // The actor's and the critic's halves share no data until the global gradient norm; with two
    // threads the critic's half runs on the helper. The arithmetic is the same either way.
    PpoLossResult<float> loss;
    const std::function<void()> actor_part = [&] {
      actor_.Forward(mb.obs, &logits_, &actor_cache_);
      PolicyLoss<float>(logits_, mb_actions_, mb.old_log_probs, mb.advantages, coef, &loss);
      actor_grad_.setZero();
      actor_.Backward(actor_cache_, loss.d_logits, &actor_grad_);
    };
    const std::function<void()> critic_part = [&] { CriticGradient(mb, coef, &loss); };
    if (helper_ != nullptr) {
      helper_->Start(&critic_part);
      actor_part();
      helper_->Wait();
    } else {
      actor_part();
      critic_part();
    }
    ApplyGradients(lr);
    return {loss.policy_loss, loss.value_loss, loss.entropy, loss.approx_kl, loss.clip_fraction};
  }

 private:
  std::vector<int> actions_;  // the rollout's, [t * num_envs + e]
  std::vector<int> step_actions_;
  std::vector<int> mb_actions_;
  Eigen::MatrixXf logits_;
  std::unique_ptr<util::HelperThread> helper_;  // set when config.threads == 2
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
