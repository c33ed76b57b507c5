// Pendulum-v1, Gymnasium 1.3.0 gymnasium/envs/classic_control/pendulum.py, bit-exact on numpy 1.24
// (golden/SPEC-continuous.md §5). State [theta, theta_dot] in radians (0 = upright, not wrapped)
// and radians per second; one explicit Euler step of dt = 0.05 s per action. Action: one torque in
// newton metres, clipped to [-2, 2] by the dynamics. Never terminates; the time limit (200) ends
// episodes.
#ifndef XRL_CORE_ENVS_PENDULUM_H_
#define XRL_CORE_ENVS_PENDULUM_H_

#include <array>

#include "core/envs/env.h"

namespace xrl::envs {

class Pendulum final : public Env {
 public:
  static constexpr double kPi = 3.141592653589793;
  static constexpr double kTwoPi = 6.283185307179586;
  static constexpr double kMaxSpeed = 8.0;   // radians per second
  static constexpr double kMaxTorque = 2.0;  // newton metres
  static constexpr double kDt = 0.05;        // seconds per step
  // 3 g / (2 l) and 3 / (m l^2) with g = 10, m = 1, l = 1: Gymnasium's expressions fold exactly.
  static constexpr double kGravityTerm = 15.0;
  static constexpr double kTorqueTerm = 3.0;
  static constexpr double kResetSpeed = 1.0;  // reset theta_dot on [-1, 1), theta on [-pi, pi)

  explicit Pendulum(const EnvSpec& spec) : Env(spec) {}

  std::unique_ptr<Env> Clone() const override { return std::make_unique<Pendulum>(*this); }

  // numpy's float remainder x % y (floor modulo: the result has the divisor's sign).
  static double FloorMod(double x, double y);
  // Gymnasium's angle_normalize: ((x + pi) % (2 pi)) - pi, in [-pi, pi).
  static double NormalizeAngle(double x) { return FloorMod(x + kPi, kTwoPi) - kPi; }

 private:
  void DrawInitialState(random::Pcg64& rng) override;
  StepResult StepContinuousDynamics(std::span<const float> action) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> state) const override;
  void ReadState(std::span<const double> state) override;

  std::array<double, 2> s_{};
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_PENDULUM_H_
