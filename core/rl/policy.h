// The policy interface shared by the teacher and every student, so evaluation and explanation
// treat them alike.
#ifndef XRL_CORE_RL_POLICY_H_
#define XRL_CORE_RL_POLICY_H_

#include <optional>
#include <span>
#include <string>

namespace xrl::rl {

// Implementations are immutable after construction; const methods are thread-safe.
class Policy {
 public:
  virtual ~Policy() = default;

  virtual const std::string& env_id() const = 0;
  virtual int obs_dim() const = 0;
  virtual int num_actions() const = 0;

  // The deterministic action for a raw observation, as the environment returned it (obs_dim()
  // float32 values).
  virtual int Act(std::span<const float> obs) const = 0;

  // The policy's probability of each action (num_actions() entries). The default is a one-hot of
  // Act(); stochastic policies override it.
  virtual void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
    const int a = Act(obs);
    for (int i = 0; i < static_cast<int>(probs.size()); ++i) probs[i] = i == a ? 1.0 : 0.0;
  }

  // The action scores whose softmax is ActionProbabilities (num_actions() entries), for policies
  // that have them (PPO and imported teachers): true and `logits` written; false (and `logits`
  // untouched) otherwise. Explanations differentiate these rather than the probabilities, which
  // float32 rounds to 1 for a near-certain policy.
  virtual bool ActionLogits(std::span<const float> /*obs*/, std::span<double> /*logits*/) const {
    return false;
  }

  // The policy's estimate of the return from `obs`, for policies that have one (a critic).
  virtual std::optional<double> StateValue(std::span<const float> /*obs*/) const {
    return std::nullopt;
  }
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_POLICY_H_
