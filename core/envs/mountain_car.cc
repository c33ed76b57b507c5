#include "core/envs/mountain_car.h"

#include <algorithm>
#include <cmath>

namespace xrl::envs {

void MountainCar::DrawInitialState(random::Pcg64& rng) {
  s_[0] = rng.Uniform(kResetLow, kResetHigh);
  s_[1] = 0.0;
}

StepResult MountainCar::StepDynamics(int action, bool /*already_terminated*/) {
  double position = s_[0];
  double velocity = s_[1];
  // The two increments are summed first, then added (SPEC §2).
  velocity = velocity +
             (static_cast<double>(action - 1) * kForce + std::cos(3.0 * position) * (-kGravity));
  velocity = std::min(std::max(velocity, -kMaxSpeed), kMaxSpeed);
  position = position + velocity;
  position = std::min(std::max(position, kMinPosition), kMaxPosition);
  if (position == kMinPosition && velocity < 0.0) velocity = 0.0;  // inelastic left wall
  s_ = {position, velocity};

  StepResult result;
  result.terminated = position >= kGoalPosition && velocity >= kGoalVelocity;
  result.reward = -1.0;
  return result;
}

void MountainCar::WriteObservation(std::span<float> obs) const {
  obs[0] = static_cast<float>(s_[0]);
  obs[1] = static_cast<float>(s_[1]);
}

void MountainCar::WriteState(std::span<double> state) const {
  state[0] = s_[0];
  state[1] = s_[1];
}

void MountainCar::ReadState(std::span<const double> state) {
  s_[0] = state[0];
  s_[1] = state[1];
}

}  // namespace xrl::envs
