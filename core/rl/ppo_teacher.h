// A trained PPO agent for a discrete action space: actor (action logits) and critic networks plus
// the frozen observation normaliser (see PpoTeacherBase for what every PPO teacher holds).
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
#include "core/rl/ppo_teacher_base.h"
#include "core/rl/running_stats.h"

namespace xrl::rl {

class PpoTeacher final : public PpoTeacherBase<Discrete> {
 public:
  // Version of the saved format written by ToJson; Load refuses any other.
  static constexpr int kFormatVersion = 1;

  // `actor` maps normalised observations to action logits, `critic` to one value.
  PpoTeacher(PpoConfig config, nn::Mlp actor, nn::Mlp critic,
             std::optional<ObservationNormalizer> normalizer);

  int num_actions() const override { return actor().output_dim(); }

  // argmax of the logits; ties to the lowest action.
  int Act(std::span<const float> obs) const override;
  // softmax of the logits.
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;
  // The actor's output (float32, widened).
  bool ActionLogits(std::span<const float> obs, std::span<double> logits) const override;

  // Same environment and architecture, identical parameter bits and normaliser statistics.
  bool Equal(const PpoTeacher& other) const { return SameModel(other); }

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
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TEACHER_H_
