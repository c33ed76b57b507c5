// Generalised advantage estimation over a rollout of T steps x N environments.
#ifndef XRL_CORE_RL_GAE_H_
#define XRL_CORE_RL_GAE_H_

#include <span>
#include <vector>

namespace xrl::rl {

// All spans are indexed [t * num_envs + e]. At a step that ended its episode:
//   terminated (MDP terminal): nothing is bootstrapped;
//   truncated only (time limit): bootstraps from final_values (V of the final observation);
// in both cases the advantage recursion restarts. last_values[e] is V of the observation after the
// last step (used when the last step did not end the episode).
struct GaeInputs {
  int num_steps = 0;
  int num_envs = 0;
  std::span<const double> rewards;
  std::span<const double> values;
  std::span<const unsigned char> terminated;
  std::span<const unsigned char> truncated;
  std::span<const double> final_values;
  std::span<const double> last_values;
  double gamma = 0.99;
  double lambda = 0.95;
};

struct GaeOutputs {
  std::vector<double> advantages;
  std::vector<double> returns;  // advantages + values: the value targets
};

GaeOutputs ComputeGae(const GaeInputs& in);

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_GAE_H_
