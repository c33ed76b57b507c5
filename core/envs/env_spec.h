// Static description of a registered environment: spaces, limits and human-readable names.
#ifndef XRL_CORE_ENVS_ENV_SPEC_H_
#define XRL_CORE_ENVS_ENV_SPEC_H_

#include <limits>
#include <string>
#include <vector>

#include "core/envs/space.h"

namespace xrl::envs {

// The bound of state components that no dynamics bound more tightly (see EnvSpec::state_low).
inline constexpr double kMaxStateMagnitude = 1e6;

struct EnvSpec {
  // Gymnasium id, e.g. "CartPole-v1".
  std::string id;
  BoxSpace observation_space;
  // Discrete-action environments: actions 0 .. n-1. Continuous ones have n = 0.
  DiscreteSpace action_space;
  // Continuous-action environments: Gymnasium's float32 Box action space (one interval per action
  // component). Empty (dim 0) for discrete ones. Exactly one of the two spaces is non-empty.
  BoxSpace action_box;
  // Gymnasium's TimeLimit: the step that reaches this count returns truncated = true.
  int max_episode_steps = 0;
  // Mean return over 100 consecutive episodes at which the task counts as solved; meaningful only
  // when has_reward_threshold (Gymnasium registers Pendulum-v1 without one).
  double reward_threshold = 0.0;
  bool has_reward_threshold = true;
  // The largest reward a single step can give (a bound, not a typical value): what the return
  // tuners' evaluations use to stop a candidate that can no longer win. +inf when unknown.
  double max_step_reward = std::numeric_limits<double>::infinity();
  // One name per observation component / action (discrete: per action; continuous: per action
  // component, e.g. "Torque") / internal-state component, in order.
  std::vector<std::string> observation_names;
  std::vector<std::string> action_names;
  std::vector<std::string> state_names;
  // The closed interval of each internal-state component that SetState accepts, in state_names
  // order (both state_dim() long): the states from which one step is defined and finishes in
  // bounded time. Components Gymnasium never bounds before integrating get the numeric bound
  // +-kMaxStateMagnitude (far beyond any reachable state; float32 observations and the next step's
  // arithmetic stay finite); Acrobot-v1's angular velocities get Gymnasium's clamps (+-4 pi,
  // +-9 pi), since its RK4 step integrates them before clamping.
  std::vector<double> state_low;
  std::vector<double> state_high;
  // Environments registered at run time: the built-in id whose PPO preset training starts from
  // ("my task is like that one"); empty for the default preset (and for every built-in).
  std::string ppo_preset;

  int obs_dim() const { return observation_space.dim(); }
  // Number of discrete actions; 0 for a continuous-action environment.
  int num_actions() const { return action_space.n; }
  bool continuous_actions() const { return action_box.dim() > 0; }
  // Float32 values in one continuous action; 0 for a discrete-action environment.
  int action_dim() const { return action_box.dim(); }
  int state_dim() const { return static_cast<int>(state_names.size()); }
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_ENV_SPEC_H_
