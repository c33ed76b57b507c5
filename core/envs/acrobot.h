// Acrobot-v1, Gymnasium 1.3.0 gymnasium/envs/classic_control/acrobot.py ("book" dynamics, no
// torque noise), bit-exact (golden/SPEC.md §3). State [theta1, theta2, omega1, omega2] in radians
// and radians per second; one RK4 step of dt = 0.2 s per action.
#ifndef XRL_CORE_ENVS_ACROBOT_H_
#define XRL_CORE_ENVS_ACROBOT_H_

#include <array>

#include "core/envs/env.h"

namespace xrl::envs {

class Acrobot final : public Env {
 public:
  static constexpr double kPi = 3.141592653589793;
  static constexpr double kTwoPi = 6.283185307179586;  // pi - (-pi)
  static constexpr double kHalfPi = 1.5707963267948966;
  static constexpr double kMaxVel1 = 12.566370614359172;  // 4 pi
  static constexpr double kMaxVel2 = 28.274333882308138;  // 9 pi
  static constexpr double kDt = 0.2;
  static constexpr double kResetBound = 0.1;

  explicit Acrobot(const EnvSpec& spec) : Env(spec) {}

  std::unique_ptr<Env> Clone() const override { return std::make_unique<Acrobot>(*this); }

 private:
  void DrawInitialState(random::Pcg64& rng) override;
  StepResult StepDynamics(int action, bool already_terminated) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> state) const override;
  void ReadState(std::span<const double> state) override;

  std::array<double, 4> s_{};
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_ACROBOT_H_
