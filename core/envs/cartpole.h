// CartPole-v1, Gymnasium 1.3.0 gymnasium/envs/classic_control/cartpole.py, bit-exact
// (golden/SPEC.md §1). State [x, x_dot, theta, theta_dot] in metres, metres per second, radians,
// radians per second; explicit Euler with tau = 0.02 s.
#ifndef XRL_CORE_ENVS_CARTPOLE_H_
#define XRL_CORE_ENVS_CARTPOLE_H_

#include <array>

#include "core/envs/env.h"

namespace xrl::envs {

class CartPole final : public Env {
 public:
  static constexpr double kGravity = 9.8;
  static constexpr double kTotalMass = 1.1;        // 0.1 (pole) + 1.0 (cart), as a double
  static constexpr double kPoleMassLength = 0.05;  // pole mass 0.1 * half length 0.5
  static constexpr double kHalfLength = 0.5;
  static constexpr double kForceMag = 10.0;
  static constexpr double kTau = 0.02;  // seconds per step
  static constexpr double kXThreshold = 2.4;
  // ((12 * 2) * pi) / 360; one ulp below 12 degrees converted directly (SPEC §1).
  static constexpr double kThetaThreshold = 0.20943951023931953;
  static constexpr double kResetBound = 0.05;

  explicit CartPole(const EnvSpec& spec) : Env(spec) {}

  std::unique_ptr<Env> Clone() const override { return std::make_unique<CartPole>(*this); }

 private:
  void DrawInitialState(random::Pcg64& rng) override;
  StepResult StepDynamics(int action, bool already_terminated) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> state) const override;
  void ReadState(std::span<const double> state) override;

  std::array<double, 4> s_{};
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_CARTPOLE_H_
