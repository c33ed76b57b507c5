#include "core/envs/acrobot.h"

#include <algorithm>
#include <cmath>

#include "core/envs/exact_math.h"

namespace xrl::envs {
namespace {

using State = std::array<double, 4>;

// Time derivative of the state under elbow torque `tau` (SPEC §3.1). The constants are the folded
// products of unit masses, lengths 1.0, centres of mass 0.5, inertias 1.0 and g = 9.8.
State Derivative(const State& y, double tau) {
  const double th1 = y[0];
  const double th2 = y[1];
  const double w1 = y[2];
  const double w2 = y[3];
  const double c2 = std::cos(th2);
  const double s2 = std::sin(th2);
  const double d1 = ((0.25 + (1.25 + c2)) + 1.0) + 1.0;
  const double d2 = (0.25 + 0.5 * c2) + 1.0;
  const double phi2 = 4.9 * std::cos((th1 + th2) - Acrobot::kHalfPi);
  const double phi1 = (((-0.5 * LibmSquare(w2)) * s2 - (w2 * w1) * s2) +
                       14.700000000000001 * std::cos(th1 - Acrobot::kHalfPi)) +
                      phi2;
  const double a2 = (((tau + (d2 / d1) * phi1) - (0.5 * LibmSquare(w1)) * s2) - phi2) /
                    (1.25 - LibmSquare(d2) / d1);
  const double a1 = -(d2 * a2 + phi1) / d1;
  return {w1, w2, a1, a2};
}

State Advance(const State& y, double h, const State& k) {
  State out;
  for (int i = 0; i < 4; ++i) out[i] = y[i] + h * k[i];
  return out;
}

// Gymnasium's wrap(): subtracts (adds) 2 pi while above pi (below -pi), each subtraction rounded.
// Within kLoopTurns turns of [-pi, pi] that loop runs here as written (at most kLoopTurns + 1
// passes, so the bits are Gymnasium's on every golden trajectory and transition). Beyond it the
// loop's cost grows with |t| and never ends once t - 2 pi == t (about 1e16), so the angle is
// reduced once, modularly: std::remainder is exact and lands in [-pi, pi] (kTwoPi / 2 == kPi).
// There the result can differ from Gymnasium's loop in the low bits the loop's roundings add up.
// Angles that large come only from a set state with angles far outside [-pi, pi] (a step from
// velocities within the clamps moves an angle by a few tens of radians at most).
double Wrap(double t) {
  constexpr double kLoopTurns = 32.0;
  if (std::abs(t) > kLoopTurns * Acrobot::kTwoPi) return std::remainder(t, Acrobot::kTwoPi);
  while (t > Acrobot::kPi) t = t - Acrobot::kTwoPi;
  while (t < -Acrobot::kPi) t = t + Acrobot::kTwoPi;
  return t;
}

}  // namespace

void Acrobot::DrawInitialState(random::Pcg64& rng) {
  // Gymnasium keeps the start state as float32 until the first step.
  for (double& v : s_) v = static_cast<float>(rng.Uniform(-kResetBound, kResetBound));
}

StepResult Acrobot::StepDynamics(int action, bool /*already_terminated*/) {
  const double tau = static_cast<double>(action - 1);
  const State& y = s_;
  const State k1 = Derivative(y, tau);
  const State k2 = Derivative(Advance(y, kDt / 2.0, k1), tau);
  const State k3 = Derivative(Advance(y, kDt / 2.0, k2), tau);
  const State k4 = Derivative(Advance(y, kDt, k3), tau);
  constexpr double kSixth = kDt / 6.0;  // 0.03333333333333333
  State next;
  for (int i = 0; i < 4; ++i) {
    next[i] = y[i] + kSixth * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i]);
  }
  s_[0] = Wrap(next[0]);
  s_[1] = Wrap(next[1]);
  s_[2] = std::min(std::max(next[2], -kMaxVel1), kMaxVel1);
  s_[3] = std::min(std::max(next[3], -kMaxVel2), kMaxVel2);

  StepResult result;
  result.terminated = (-std::cos(s_[0]) - std::cos(s_[1] + s_[0])) > 1.0;
  result.reward = result.terminated ? 0.0 : -1.0;
  return result;
}

void Acrobot::WriteObservation(std::span<float> obs) const {
  obs[0] = static_cast<float>(std::cos(s_[0]));
  obs[1] = static_cast<float>(std::sin(s_[0]));
  obs[2] = static_cast<float>(std::cos(s_[1]));
  obs[3] = static_cast<float>(std::sin(s_[1]));
  obs[4] = static_cast<float>(s_[2]);
  obs[5] = static_cast<float>(s_[3]);
}

void Acrobot::WriteState(std::span<double> state) const {
  for (int i = 0; i < 4; ++i) state[i] = s_[i];
}

void Acrobot::ReadState(std::span<const double> state) {
  for (int i = 0; i < 4; ++i) s_[i] = state[i];
}

}  // namespace xrl::envs
