// MountainCarContinuous-v0, Gymnasium 1.3.0
// gymnasium/envs/classic_control/continuous_mountain_car.py, bit-exact on numpy 1.24
// (golden/SPEC-continuous.md §6). State [position, velocity] in position units and position units
// per step, stored as float32 values after every step (double after a reset, as Gymnasium keeps
// them). Action: one force, clipped to [-1, 1] by the dynamics; the reward charges the unclipped
// action (0.1 a^2 per step) and pays 100 on reaching the goal.
#ifndef XRL_CORE_ENVS_MOUNTAIN_CAR_CONTINUOUS_H_
#define XRL_CORE_ENVS_MOUNTAIN_CAR_CONTINUOUS_H_

#include <array>

#include "core/envs/env.h"

namespace xrl::envs {

class MountainCarContinuous final : public Env {
 public:
  static constexpr double kMinAction = -1.0;
  static constexpr double kMaxAction = 1.0;
  static constexpr double kMinPosition = -1.2;
  static constexpr double kMaxPosition = 0.6;
  static constexpr double kMaxSpeed = 0.07;
  static constexpr double kGoalPosition = 0.45;
  static constexpr double kGoalVelocity = 0.0;
  static constexpr double kPower = 0.0015;
  static constexpr double kGravity = 0.0025;
  static constexpr double kGoalReward = 100.0;
  static constexpr double kActionCost = 0.1;  // per squared unit of (unclipped) action
  static constexpr double kResetLow = -0.6;
  static constexpr double kResetHigh = -0.4;

  explicit MountainCarContinuous(const EnvSpec& spec) : Env(spec) {}

  std::unique_ptr<Env> Clone() const override {
    return std::make_unique<MountainCarContinuous>(*this);
  }

 private:
  void DrawInitialState(random::Pcg64& rng) override;
  StepResult StepContinuousDynamics(std::span<const float> action) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> state) const override;
  void ReadState(std::span<const double> state) override;

  std::array<double, 2> s_{};
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_MOUNTAIN_CAR_CONTINUOUS_H_
