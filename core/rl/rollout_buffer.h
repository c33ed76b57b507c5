// What one PPO rollout stores for either action kind (the actions themselves are the trainer's:
// ids or float vectors), and the advantages computed from it.
#ifndef XRL_CORE_RL_ROLLOUT_BUFFER_H_
#define XRL_CORE_RL_ROLLOUT_BUFFER_H_

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "core/rl/gae.h"

namespace xrl::rl {

// Indexed [t * num_envs + e]; observations are columns.
struct RolloutBuffer {
  Eigen::MatrixXf obs;           // obs_dim x (T*N), normalised as the networks saw them
  std::vector<float> log_probs;  // of the sampled actions under the policy that sampled them
  std::vector<double> values;
  std::vector<double> rewards;  // normalised when normalize_reward
  std::vector<unsigned char> terminated;
  std::vector<unsigned char> truncated;
  std::vector<double> final_values;  // V(final obs) where truncated

  RolloutBuffer(int obs_dim, int num_steps, int num_envs);

  int num_steps() const { return num_steps_; }
  int num_envs() const { return num_envs_; }
  int size() const { return num_steps_ * num_envs_; }

  // GAE (gae.h) over the whole buffer; last_values[e] = V(observation after the last step).
  GaeOutputs Advantages(std::span<const double> last_values, double gamma, double lambda) const;

 private:
  int num_steps_;
  int num_envs_;
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_ROLLOUT_BUFFER_H_
