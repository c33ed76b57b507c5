#include "core/rl/gae.h"

namespace xrl::rl {

GaeOutputs ComputeGae(const GaeInputs& in) {
  const int n = in.num_envs;
  GaeOutputs out;
  out.advantages.assign(static_cast<size_t>(in.num_steps) * n, 0.0);
  out.returns.assign(out.advantages.size(), 0.0);
  for (int e = 0; e < n; ++e) {
    double next_advantage = 0.0;
    for (int t = in.num_steps - 1; t >= 0; --t) {
      const size_t i = static_cast<size_t>(t) * n + e;
      const bool ended = in.terminated[i] || in.truncated[i];
      double next_value;
      if (in.terminated[i]) {
        next_value = 0.0;
      } else if (in.truncated[i]) {
        next_value = in.final_values[i];
      } else if (t + 1 < in.num_steps) {
        next_value = in.values[i + n];
      } else {
        next_value = in.last_values[e];
      }
      const double delta = in.rewards[i] + in.gamma * next_value - in.values[i];
      const double carried = ended ? 0.0 : next_advantage;
      next_advantage = delta + in.gamma * in.lambda * carried;
      out.advantages[i] = next_advantage;
      out.returns[i] = next_advantage + in.values[i];
    }
  }
  return out;
}

}  // namespace xrl::rl
