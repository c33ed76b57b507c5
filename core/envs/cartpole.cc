#include "core/envs/cartpole.h"

#include <cmath>

namespace xrl::envs {

void CartPole::DrawInitialState(random::Pcg64& rng) {
  for (double& v : s_) v = rng.Uniform(-kResetBound, kResetBound);
}

StepResult CartPole::StepDynamics(int action, bool already_terminated) {
  const double x = s_[0];
  const double x_dot = s_[1];
  const double theta = s_[2];
  const double theta_dot = s_[3];
  const double force = action == 1 ? kForceMag : -kForceMag;
  const double cos_theta = std::cos(theta);
  const double sin_theta = std::sin(theta);

  // Evaluation order follows SPEC §1 exactly; squares are plain products here.
  const double temp =
      (force + (kPoleMassLength * (theta_dot * theta_dot)) * sin_theta) / kTotalMass;
  const double theta_acc =
      (kGravity * sin_theta - cos_theta * temp) /
      (kHalfLength * (4.0 / 3.0 - (0.1 * (cos_theta * cos_theta)) / kTotalMass));
  const double x_acc = temp - ((kPoleMassLength * theta_acc) * cos_theta) / kTotalMass;

  s_[0] = x + kTau * x_dot;
  s_[1] = x_dot + kTau * x_acc;
  s_[2] = theta + kTau * theta_dot;
  s_[3] = theta_dot + kTau * theta_acc;

  StepResult result;
  result.terminated = s_[0] < -kXThreshold || s_[0] > kXThreshold || s_[2] < -kThetaThreshold ||
                      s_[2] > kThetaThreshold;
  // Gymnasium pays 1.0 on the terminating step and 0.0 on out-of-bounds steps after it.
  result.reward = (result.terminated && already_terminated) ? 0.0 : 1.0;
  return result;
}

void CartPole::WriteObservation(std::span<float> obs) const {
  for (int i = 0; i < 4; ++i) obs[i] = static_cast<float>(s_[i]);
}

void CartPole::WriteState(std::span<double> state) const {
  for (int i = 0; i < 4; ++i) state[i] = s_[i];
}

void CartPole::ReadState(std::span<const double> state) {
  for (int i = 0; i < 4; ++i) s_[i] = state[i];
}

}  // namespace xrl::envs
