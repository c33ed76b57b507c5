// What both PPO teachers (PpoTeacher for Discrete actions, GaussianPpoTeacher for Box actions)
// hold and do alike: the configuration, the actor and critic networks, the frozen observation
// normaliser, the critic's value with its reward scale, equality and the shared part of the saved
// JSON. PpoKind<S> names what differs per action space.
#ifndef XRL_CORE_RL_PPO_TEACHER_BASE_H_
#define XRL_CORE_RL_PPO_TEACHER_BASE_H_

#include <Eigen/Dense>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/envs/env_spec.h"
#include "core/nn/mlp.h"
#include "core/rl/action_space.h"
#include "core/rl/gaussian_ppo_config.h"
#include "core/rl/ppo_config.h"
#include "core/rl/running_stats.h"
#include "core/util/json_reader.h"

namespace xrl::rl {

template <ActionSpace S>
struct PpoKind;

template <>
struct PpoKind<Discrete> {
  using Config = PpoConfig;
  static const PpoConfig& Shared(const PpoConfig& c) { return c; }
  // The actor's output width: one logit per action.
  static int PolicyOutputs(const envs::EnvSpec& spec) { return spec.num_actions(); }
};

template <>
struct PpoKind<Box> {
  using Config = GaussianPpoConfig;
  static const PpoConfig& Shared(const GaussianPpoConfig& c) { return c.ppo; }
  // The actor's output width: the action mean.
  static int PolicyOutputs(const envs::EnvSpec& spec) { return spec.action_dim(); }
};

// Implementations are immutable after construction; const methods are thread-safe.
template <ActionSpace S>
class PpoTeacherBase : public S::Policy {
 public:
  using Config = typename PpoKind<S>::Config;

  const std::string& env_id() const override { return PpoKind<S>::Shared(config_).env_id; }
  int obs_dim() const override { return actor_.input_dim(); }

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

  const Config& config() const { return config_; }
  const nn::Mlp& actor() const { return actor_; }
  const nn::Mlp& critic() const { return critic_; }
  const std::optional<ObservationNormalizer>& normalizer() const { return normalizer_; }

 protected:
  // `actor` maps normalised observations to the policy's outputs, `critic` to one value.
  PpoTeacherBase(Config config, nn::Mlp actor, nn::Mlp critic,
                 std::optional<ObservationNormalizer> normalizer);

  // Normalised observation as a one-column matrix.
  Eigen::MatrixXf Prepare(std::span<const float> obs) const;
  // The actor's output (float32) for a raw observation.
  Eigen::MatrixXf ActorOutput(std::span<const float> obs) const;
  // Same environment and architecture, identical parameter bits, normaliser statistics and
  // reward scale.
  bool SameModel(const PpoTeacherBase& other) const;

  // {"format", "version", "env_id" (= the config's), "config", "actor" and "critic" {"sizes",
  // "activation", "params"}, "obs_normalizer" (null if none), "reward_scale"}.
  nlohmann::json SharedJson(const char* format, int version) const;

  // What SharedJson's keys hold, read back.
  struct Parts {
    Config config;
    nn::Mlp actor;
    nn::Mlp critic;
    std::optional<ObservationNormalizer> normalizer;
    double reward_scale = 1.0;
  };
  // Reads SharedJson's keys (`what` names the model in errors) and, after the networks, lets
  // `read_extra` (may be null) read the kind's own keys with the same reader. Every key is
  // required except "reward_scale" (files saved before it was recorded: 1) and the config's
  // fields (the config's defaults, as ApplyJson). Errors name the key. `expected_env_id`, when
  // non-empty, must match the model's.
  static absl::StatusOr<Parts> ReadShared(
      const nlohmann::json& j, const char* format, int version, const char* what,
      std::string_view expected_env_id,
      const std::function<void(util::JsonReader&, const Config&, const envs::EnvSpec&,
                               const nn::Mlp& actor)>& read_extra);

 private:
  Config config_;
  nn::Mlp actor_;
  nn::Mlp critic_;
  std::optional<ObservationNormalizer> normalizer_;
  double reward_scale_ = 1.0;
};

extern template class PpoTeacherBase<Discrete>;
extern template class PpoTeacherBase<Box>;

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_PPO_TEACHER_BASE_H_
