#include "core/rl/rollout_buffer.h"

namespace xrl::rl {

RolloutBuffer::RolloutBuffer(int obs_dim, int num_steps, int num_envs)
    : obs(obs_dim, num_steps * num_envs),
      log_probs(num_steps * num_envs),
      values(num_steps * num_envs),
      rewards(num_steps * num_envs),
      terminated(num_steps * num_envs),
      truncated(num_steps * num_envs),
      final_values(num_steps * num_envs),
      num_steps_(num_steps),
      num_envs_(num_envs) {}

GaeOutputs RolloutBuffer::Advantages(std::span<const double> last_values, double gamma,
                                     double lambda) const {
  GaeInputs in;
  in.num_steps = num_steps_;
  in.num_envs = num_envs_;
  in.rewards = rewards;
  in.values = values;
  in.terminated = terminated;
  in.truncated = truncated;
  in.final_values = final_values;
  in.last_values = last_values;
  in.gamma = gamma;
  in.lambda = lambda;
  return ComputeGae(in);
}

}  // namespace xrl::rl
