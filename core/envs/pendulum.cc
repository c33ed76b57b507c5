#include "core/envs/pendulum.h"

#include <algorithm>
#include <cmath>

#include "core/envs/exact_math.h"

namespace xrl::envs {

double Pendulum::FloorMod(double x, double y) {
  double r = std::fmod(x, y);
  if (r != 0.0) {
    if ((y < 0.0) != (r < 0.0)) r += y;
  } else {
    r = std::copysign(0.0, y);  // numpy: a zero remainder takes the divisor's sign
  }
  return r;
}

void Pendulum::DrawInitialState(random::Pcg64& rng) {
  // One uniform(low=-high, high=high) call of size 2: theta first, then theta_dot.
  s_[0] = rng.Uniform(-kPi, kPi);
  s_[1] = rng.Uniform(-kResetSpeed, kResetSpeed);
}

StepResult Pendulum::StepContinuousDynamics(std::span<const float> action) {
  const double th = s_[0];
  const double w = s_[1];
  // The bounds are exact floats, so clipping the float32 action in double is exact.
  const double u = std::min(std::max(static_cast<double>(action[0]), -kMaxTorque), kMaxTorque);
  // Squares are libm's pow (SPEC §5); the cost uses the old state, summed left to right.
  const double costs =
      (LibmSquare(NormalizeAngle(th)) + 0.1 * LibmSquare(w)) + 0.001 * LibmSquare(u);
  double new_w = w + (kGravityTerm * std::sin(th) + kTorqueTerm * u) * kDt;
  new_w = std::min(std::max(new_w, -kMaxSpeed), kMaxSpeed);
  const double new_th = th + new_w * kDt;  // the new, clipped velocity
  s_ = {new_th, new_w};

  StepResult result;
  result.reward = -costs;
  result.terminated = false;
  return result;
}

void Pendulum::WriteObservation(std::span<float> obs) const {
  obs[0] = static_cast<float>(std::cos(s_[0]));
  obs[1] = static_cast<float>(std::sin(s_[0]));
  obs[2] = static_cast<float>(s_[1]);
}

void Pendulum::WriteState(std::span<double> state) const {
  state[0] = s_[0];
  state[1] = s_[1];
}

void Pendulum::ReadState(std::span<const double> state) {
  s_[0] = state[0];
  s_[1] = state[1];
}

}  // namespace xrl::envs
