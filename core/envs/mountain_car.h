// MountainCar-v0, Gymnasium 1.3.0 gymnasium/envs/classic_control/mountain_car.py, bit-exact
// (golden/SPEC.md §2). State [position, velocity] in position units and position units per step.
#ifndef XRL_CORE_ENVS_MOUNTAIN_CAR_H_
#define XRL_CORE_ENVS_MOUNTAIN_CAR_H_

#include <array>

#include "core/envs/env.h"

namespace xrl::envs {

class MountainCar final : public Env {
 public:
  static constexpr double kMinPosition = -1.2;
  static constexpr double kMaxPosition = 0.6;
  static constexpr double kMaxSpeed = 0.07;
  static constexpr double kGoalPosition = 0.5;
  static constexpr double kGoalVelocity = 0.0;
  static constexpr double kForce = 0.001;
  static constexpr double kGravity = 0.0025;
  static constexpr double kResetLow = -0.6;
  static constexpr double kResetHigh = -0.4;

  explicit MountainCar(const EnvSpec& spec) : Env(spec) {}

  std::unique_ptr<Env> Clone() const override { return std::make_unique<MountainCar>(*this); }

 private:
  void DrawInitialState(random::Pcg64& rng) override;
  StepResult StepDynamics(int action, bool already_terminated) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> state) const override;
  void ReadState(std::span<const double> state) override;

  std::array<double, 2> s_{};
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_MOUNTAIN_CAR_H_
