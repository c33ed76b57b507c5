// Static description of a registered environment: spaces, limits and human-readable names.
#ifndef XRL_CORE_ENVS_ENV_SPEC_H_
#define XRL_CORE_ENVS_ENV_SPEC_H_

#include <string>
#include <vector>

#include "core/envs/space.h"

namespace xrl::envs {

struct EnvSpec {
  // Gymnasium id, e.g. "CartPole-v1".
  std::string id;
  BoxSpace observation_space;
  DiscreteSpace action_space;
  // Gymnasium's TimeLimit: the step that reaches this count returns truncated = true.
  int max_episode_steps = 0;
  // Mean return over 100 consecutive episodes at which the task counts as solved.
  double reward_threshold = 0.0;
  // One name per observation component / action / internal-state component, in order.
  std::vector<std::string> observation_names;
  std::vector<std::string> action_names;
  std::vector<std::string> state_names;

  int obs_dim() const { return observation_space.dim(); }
  int num_actions() const { return action_space.n; }
  int state_dim() const { return static_cast<int>(state_names.size()); }
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_ENV_SPEC_H_
