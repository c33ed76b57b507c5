// Hand-written policies for tests (fakes of rl::Policy).
#ifndef XRL_TESTS_FAKE_POLICIES_H_
#define XRL_TESTS_FAKE_POLICIES_H_

#include <optional>
#include <span>
#include <string>

#include "core/rl/policy.h"

namespace xrl::testing {

// The golden data's CartPole controller: push towards where the pole is falling.
class CartPolePdPolicy final : public rl::Policy {
 public:
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return 4; }
  int num_actions() const override { return 2; }
  int Act(std::span<const float> o) const override {
    return o[2] + 0.5f * o[3] + 0.01f * o[0] + 0.1f * o[1] > 0 ? 1 : 0;
  }

 private:
  std::string id_ = "CartPole-v1";
};

// Always the same action in `env_id`; with `value`, a critic that says `value` everywhere.
class ConstantPolicy final : public rl::Policy {
 public:
  ConstantPolicy(std::string env_id, int obs_dim, int num_actions, int action,
                 std::optional<double> value = std::nullopt)
      : id_(std::move(env_id)),
        obs_dim_(obs_dim),
        num_actions_(num_actions),
        action_(action),
        value_(value) {}
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return num_actions_; }
  int Act(std::span<const float>) const override { return action_; }
  std::optional<double> StateValue(std::span<const float>) const override { return value_; }

 private:
  std::string id_;
  int obs_dim_;
  int num_actions_;
  int action_;
  std::optional<double> value_;
};

}  // namespace xrl::testing

#endif  // XRL_TESTS_FAKE_POLICIES_H_
