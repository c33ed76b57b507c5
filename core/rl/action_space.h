// The two action kinds xrl serves, as traits that code written once for both is templated on
// (the way PpoRun in core/rl/ppo_run.h serves the two PPO trainers): Discrete (a Gymnasium
// Discrete space: one action id per step) and Box (a Gymnasium Box space: action_dim floats per
// step, clipped to the environment's bounds).
#ifndef XRL_CORE_RL_ACTION_SPACE_H_
#define XRL_CORE_RL_ACTION_SPACE_H_

#include <concepts>

#include "core/rl/continuous_policy.h"
#include "core/rl/policy.h"

namespace xrl::rl {

struct Discrete {
  // The interface every policy of this kind implements.
  using Policy = rl::Policy;
  static constexpr bool kContinuous = false;
};

struct Box {
  using Policy = rl::ContinuousPolicy;
  static constexpr bool kContinuous = true;
};

template <typename S>
concept ActionSpace = std::same_as<S, Discrete> || std::same_as<S, Box>;

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_ACTION_SPACE_H_
