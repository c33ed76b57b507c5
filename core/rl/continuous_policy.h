// The policy interface for continuous-action environments (Box action spaces), the counterpart of
// rl::Policy: the Gaussian PPO teacher and the regression students implement it, so evaluation
// and fidelity treat them alike.
#ifndef XRL_CORE_RL_CONTINUOUS_POLICY_H_
#define XRL_CORE_RL_CONTINUOUS_POLICY_H_

#include <optional>
#include <span>
#include <string>

namespace xrl::rl {

// Implementations are immutable after construction; const methods are thread-safe.
class ContinuousPolicy {
 public:
  virtual ~ContinuousPolicy() = default;

  virtual const std::string& env_id() const = 0;
  virtual int obs_dim() const = 0;
  // Float values in one action (the environment's action_dim()).
  virtual int action_dim() const = 0;

  // The deterministic action for a raw observation (obs_dim() float32 values, as the environment
  // returned it), clipped to the environment's action box. Writes action_dim() values.
  virtual void Act(std::span<const float> obs, std::span<float> action) const = 0;

  // The policy's estimate of the return from `obs`, for policies that have one (a critic).
  virtual std::optional<double> StateValue(std::span<const float> /*obs*/) const {
    return std::nullopt;
  }
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_CONTINUOUS_POLICY_H_
