// A trained PPO agent: actor and critic networks plus the frozen observation normaliser.
#ifndef XRL_CORE_RL_PPO_TEACHER_H_
#define XRL_CORE_RL_PPO_TEACHER_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/nn/mlp.h"
#include "core/rl/policy.h"
#include "core/rl/ppo_config.h"
#include "core/rl/running_stats.h"

namespace xrl::rl {

class PpoTeacher final : public Policy {
 public:
  // Version of the saved format written by ToJson; Load refuses any other.
  static constexpr int kFormatVersion = 1;

  // `actor` maps normalised observations to action logits, `critic` to one value.
  PpoTeacher(PpoConfig config, nn::Mlp actor, nn::Mlp critic,
             std::optional<ObservationNormalizer> normalizer);

  const std::string& env_id() const override { return config_.env_id; }
  int obs_dim() const override { return actor_.input_dim(); }
  int num_actions() const override { return actor_.output_dim(); }

  // argmax of the logits; ties to the lowest action.
  int Act(std::span<const float> obs) const override;
  // softmax of the logits.
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;
  // The actor's output (float32, widened).
  bool ActionLogits(std::span<const float> obs, std::span<double> logits) const override;
  // The critic's estimate of the return from `obs`, in the units it was trained on: rewards times
  // reward_scale().
  double Value(std::span<const float> obs) const;
  // What training multiplied rewards by before the critic learnt them: 1 / the running std of the
  // discounted return when the config normalises rewards (its value when this model was
  // selected), else 1. So Value(obs) / reward_scale() is in raw reward units.
  double reward_scale() const { return reward_scale_; }
  void set_reward_scale(double scale) { reward_scale_ = scale; }
  // Value(obs) in raw reward units (divided by reward_scale()).
  std::optional<double> StateValue(std::span<const float> obs) const override {
    return Value(obs) / reward_scale_;
  }

  const PpoConfig& config() const { return config_; }
  const nn::Mlp& actor() const { return actor_; }
  const nn::Mlp& critic() const { return critic_; }
  const std::optional<ObservationNormalizer>& normalizer() const { return normalizer_; }

  // Same architecture, identical parameter bits and normaliser statistics.
  bool Equal(const PpoTeacher& other) const;

  // {"format": "xrl.ppo_teacher", "version", "env_id" (= config.env_id), "config" (PpoConfig),
  // "actor" and "critic" {"sizes", "activation", "params"}, "obs_normalizer" (null if none),
  // "reward_scale"}.
  nlohmann::json ToJson() const;
  // Parses ToJson's output; every key is required except "reward_scale" (files saved before it
  // was recorded: 1) and the config's fields (PpoConfig's defaults, as ApplyJson). Errors name the
  // key. `expected_env_id`, when non-empty, must match the model's.
  static absl::StatusOr<PpoTeacher> FromJson(const nlohmann::json& j,
                                             std::string_view expected_env_id = "");
  // Crash-safe save (temporary file and rename) and load of ToJson's output.
  absl::Status Save(const std::string& path) const;
  static absl::StatusOr<PpoTeacher> Load(const std::string& path,
                                         std::string_view expected_env_id = "");

 private:
  // Normalised observation as a one-column matrix.
  Eigen::MatrixXf Prepare(std::span<const float> obs) const;

  PpoConfig config_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  std::optional<ObservationNormalizer> normalizer_;
  double reward_scale_ = 1.0;
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TEACHER_H_
