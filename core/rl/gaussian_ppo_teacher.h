// A trained PPO agent with a Gaussian policy (continuous actions): actor (mean) and critic
// networks, the learnt log standard deviation and the frozen observation normaliser (see
// PpoTeacherBase for what every PPO teacher holds).
#ifndef XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_
#define XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/nn/mlp.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_teacher_base.h"
#include "core/rl/running_stats.h"

namespace xrl::rl {

class GaussianPpoTeacher final : public PpoTeacherBase<Box> {
 public:
  static constexpr int kFormatVersion = 1;

  // `actor` maps normalised observations to the action mean, `critic` to one value. `log_std`:
  // action_dim entries, or with config.use_sde latent_dim x action_dim (column-major), latent_dim
  // = the actor's last hidden width. Precondition: config is valid and the shapes fit.
  GaussianPpoTeacher(GaussianPpoConfig config, nn::Mlp actor, nn::Mlp critic,
                     Eigen::VectorXf log_std, std::optional<ObservationNormalizer> normalizer);

  int action_dim() const override { return actor().output_dim(); }
  // The mean, rounded to float32 and clipped to the action box (SB3's deterministic action).
  void Act(std::span<const float> obs, std::span<float> action) const override;
  // The unclipped mean.
  void Mean(std::span<const float> obs, std::span<float> mean) const;
  // log sigma of the action distribution at `obs` (action_dim values; state-independent without
  // gSDE).
  std::vector<float> LogSigma(std::span<const float> obs) const;

  const Eigen::VectorXf& log_std() const { return log_std_; }

  // Same configuration and architecture, identical parameter bits (log_std included) and
  // normaliser statistics.
  bool Equal(const GaussianPpoTeacher& other) const;

  // {"format": "xrl.gaussian_ppo_teacher", "version", "env_id", "config" (GaussianPpoConfig),
  //  "actor", "critic" ({"sizes", "activation", "params"}), "log_std", "obs_normalizer" (null if
  //  none), "reward_scale"}. FromJson requires every key but "reward_scale" (1 when absent, as
  // PpoTeacher's); errors name it. `expected_env_id`, when non-empty, must match.
  nlohmann::json ToJson() const;
  static absl::StatusOr<GaussianPpoTeacher> FromJson(const nlohmann::json& j,
                                                     std::string_view expected_env_id = "");

 private:
  Eigen::VectorXf log_std_;
  std::vector<float> low_;
  std::vector<float> high_;
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_
