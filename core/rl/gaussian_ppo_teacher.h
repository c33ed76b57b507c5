// A trained PPO agent with a Gaussian policy (continuous actions): actor (mean) and critic
// networks, the learnt log standard deviation and the frozen observation normaliser.
#ifndef XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_
#define XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/nn/mlp.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/running_stats.h"

namespace xrl::rl {

class GaussianPpoTeacher final : public ContinuousPolicy {
 public:
  static constexpr int kFormatVersion = 1;

  // `actor` maps normalised observations to the action mean, `critic` to one value. `log_std`:
  // action_dim entries, or with config.use_sde latent_dim x action_dim (column-major), latent_dim
  // = the actor's last hidden width. Precondition: config is valid and the shapes fit.
  GaussianPpoTeacher(GaussianPpoConfig config, nn::Mlp actor, nn::Mlp critic,
                     Eigen::VectorXf log_std, std::optional<ObservationNormalizer> normalizer);

  const std::string& env_id() const override { return config_.ppo.env_id; }
  int obs_dim() const override { return actor_.input_dim(); }
  int action_dim() const override { return actor_.output_dim(); }
  // The mean, rounded to float32 and clipped to the action box (SB3's deterministic action).
  void Act(std::span<const float> obs, std::span<float> action) const override;
  // The unclipped mean.
  void Mean(std::span<const float> obs, std::span<float> mean) const;
  // log sigma of the action distribution at `obs` (action_dim values; state-independent without
  // gSDE).
  std::vector<float> LogSigma(std::span<const float> obs) const;
  // The critic's estimate in training units (rewards times reward_scale()).
  double Value(std::span<const float> obs) const;
  double reward_scale() const { return reward_scale_; }
  void set_reward_scale(double scale) { reward_scale_ = scale; }
  std::optional<double> StateValue(std::span<const float> obs) const override {
    return Value(obs) / reward_scale_;
  }

  const GaussianPpoConfig& config() const { return config_; }
  const nn::Mlp& actor() const { return actor_; }
  const nn::Mlp& critic() const { return critic_; }
  const Eigen::VectorXf& log_std() const { return log_std_; }
  const std::optional<ObservationNormalizer>& normalizer() const { return normalizer_; }

  // Same architecture, identical parameter bits and normaliser statistics.
  bool Equal(const GaussianPpoTeacher& other) const;

  // {"format": "xrl.gaussian_ppo_teacher", "version", "env_id", "config" (GaussianPpoConfig),
  //  "actor", "critic" ({"sizes", "activation", "params"}), "log_std", "obs_normalizer" (null if
  //  none), "reward_scale"}. FromJson requires every key; errors name it. `expected_env_id`, when
  // non-empty, must match.
  nlohmann::json ToJson() const;
  static absl::StatusOr<GaussianPpoTeacher> FromJson(const nlohmann::json& j,
                                                     std::string_view expected_env_id = "");

 private:
  Eigen::MatrixXf Prepare(std::span<const float> obs) const;

  GaussianPpoConfig config_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  Eigen::VectorXf log_std_;
  std::optional<ObservationNormalizer> normalizer_;
  std::vector<float> low_;
  std::vector<float> high_;
  double reward_scale_ = 1.0;
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAUSSIAN_PPO_TEACHER_H_
