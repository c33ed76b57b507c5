#include "core/envs/mountain_car_continuous.h"

#include <algorithm>
#include <cmath>

#include "core/envs/exact_math.h"

namespace xrl::envs {

void MountainCarContinuous::DrawInitialState(random::Pcg64& rng) {
  s_[0] = rng.Uniform(kResetLow, kResetHigh);
  s_[1] = 0.0;
}

StepResult MountainCarContinuous::StepContinuousDynamics(std::span<const float> action) {
  // numpy 1.24 promotes the float32 values to double: all arithmetic below is double (SPEC §6).
  const double a = static_cast<double>(action[0]);
  const double force = std::min(std::max(a, kMinAction), kMaxAction);
  double position = s_[0];
  double velocity = s_[1];
  velocity = velocity + (force * kPower - kGravity * std::cos(3.0 * position));
  velocity = std::min(std::max(velocity, -kMaxSpeed), kMaxSpeed);
  position = position + velocity;
  position = std::min(std::max(position, kMinPosition), kMaxPosition);
  if (position == kMinPosition && velocity < 0.0) velocity = 0.0;  // inelastic left wall

  StepResult result;
  // Decided on the double values, before the state is rounded to float32.
  result.terminated = position >= kGoalPosition && velocity >= kGoalVelocity;
  result.reward = (result.terminated ? kGoalReward : 0.0) - LibmSquare(a) * kActionCost;
  // Invariant: after a step the state holds float32 values (RoundToFloat32: see exact_math.h).
  s_ = {RoundToFloat32(position), RoundToFloat32(velocity)};
  return result;
}

void MountainCarContinuous::WriteObservation(std::span<float> obs) const {
  obs[0] = static_cast<float>(s_[0]);
  obs[1] = static_cast<float>(s_[1]);
}

void MountainCarContinuous::WriteState(std::span<double> state) const {
  state[0] = s_[0];
  state[1] = s_[1];
}

void MountainCarContinuous::ReadState(std::span<const double> state) {
  s_[0] = state[0];
  s_[1] = state[1];
}

}  // namespace xrl::envs
