#include "core/envs/env.h"

#include <cassert>
#include <cmath>
#include <cstdlib>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace xrl::envs {
namespace {

// Shortest text that reads back as the same double for the bounds' irrational values (4 pi),
// plain for round ones ("1e+06" for 1e6).
std::string FormatBound(double v) {
  for (int digits = 6; digits < 17; ++digits) {
    const std::string text = absl::StrFormat("%.*g", digits, v);
    if (std::strtod(text.c_str(), nullptr) == v) return text;
  }
  return absl::StrFormat("%.17g", v);
}

}  // namespace

void Env::Reset(std::optional<uint64_t> seed, std::span<float> obs) {
  assert(static_cast<int>(obs.size()) == obs_dim());
  ResetDynamics(seed);
  elapsed_steps_ = 0;
  already_terminated_ = false;
  WriteObservation(obs);
}

void Env::ResetDynamics(std::optional<uint64_t> seed) {
  if (seed.has_value()) rng_ = random::Pcg64(*seed);
  DrawInitialState(rng_);
}

StepResult Env::Step(int action, std::span<float> obs) {
  assert(spec_->action_space.Contains(action));
  assert(static_cast<int>(obs.size()) == obs_dim());
  return FinishStep(StepDynamics(action, already_terminated_), obs);
}

StepResult Env::Step(std::span<const float> action, std::span<float> obs) {
  assert(ValidateAction(action).ok());
  assert(static_cast<int>(obs.size()) == obs_dim());
  return FinishStep(StepContinuousDynamics(action), obs);
}

StepResult Env::FinishStep(StepResult result, std::span<float> obs) {
  if (result.terminated) already_terminated_ = true;
  ++elapsed_steps_;
  // A StepDynamics result with truncated set (an injected environment's own time limit) stays
  // truncated; built-in dynamics never set it.
  result.truncated =
      result.truncated || (max_episode_steps_ > 0 && elapsed_steps_ >= max_episode_steps_);
  WriteObservation(obs);
  return result;
}

StepResult Env::StepDynamics(int /*action*/, bool /*already_terminated*/) {
  assert(false && "discrete step of a continuous-action environment");
  return {};
}

StepResult Env::StepContinuousDynamics(std::span<const float> /*action*/) {
  assert(false && "continuous step of a discrete-action environment");
  return {};
}

absl::Status Env::ValidateAction(int action) const {
  if (spec_->action_space.Contains(action)) return absl::OkStatus();
  if (continuous_actions()) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " has continuous actions (",
                                                   action_dim(), " float values), not action ids"));
  }
  return absl::InvalidArgumentError(absl::StrCat("action ", action, " is out of range for ",
                                                 spec_->id, ": allowed 0..", num_actions() - 1));
}

absl::Status Env::ValidateAction(std::span<const float> action) const {
  if (!continuous_actions()) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " has discrete actions 0..",
                                                   num_actions() - 1, ", not float values"));
  }
  if (static_cast<int>(action.size()) != action_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("action has ", action.size(), " values; ",
                                                   spec_->id, " needs ", action_dim()));
  }
  for (size_t i = 0; i < action.size(); ++i) {
    if (std::isnan(action[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("action[", i, "] (", spec_->action_names[i], ") is NaN"));
    }
  }
  return absl::OkStatus();
}

absl::Status Env::CheckState(std::span<const double> state) const {
  if (static_cast<int>(state.size()) != state_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat("state has ", state.size(), " values; ", spec_->id, " needs ", state_dim()));
  }
  for (size_t i = 0; i < state.size(); ++i) {
    if (!std::isfinite(state[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("state[", i, "] (", spec_->state_names[i], ") is not a finite number"));
    }
    // Outside the stated range a step may not be defined or may not finish (Acrobot's RK4 from
    // a velocity of 1e6 gave angles of 1e14); 1e308 gave infinite observations and NaN states.
    const double low = spec_->state_low[i];
    const double high = spec_->state_high[i];
    if (state[i] < low || state[i] > high) {
      return absl::InvalidArgumentError(
          absl::StrCat("state[", i, "] (", spec_->state_names[i], ") = ", FormatBound(state[i]),
                       " is out of range for ", spec_->id, ": allowed ", FormatBound(low), "..",
                       FormatBound(high)));
    }
  }
  return absl::OkStatus();
}

absl::Status Env::SetState(std::span<const double> state, std::span<float> obs,
                           bool already_terminated) {
  if (absl::Status s = CheckState(state); !s.ok()) return s;
  assert(static_cast<int>(obs.size()) == obs_dim());
  ReadState(state);
  elapsed_steps_ = 0;
  already_terminated_ = already_terminated;
  WriteObservation(obs);
  return absl::OkStatus();
}

std::vector<double> Env::GetState() const {
  std::vector<double> state(state_dim());
  WriteState(state);
  return state;
}

EnvSnapshot Env::Save() const {
  return {GetState(), rng_.RawState(), elapsed_steps_, max_episode_steps_, already_terminated_};
}

absl::Status Env::Restore(const EnvSnapshot& snapshot) {
  if (static_cast<int>(snapshot.state.size()) != state_dim()) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " snapshot: ", snapshot.state.size(),
                                                   " state values, ", state_dim(), " expected"));
  }
  if (absl::Status s = CheckState(snapshot.state); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " snapshot: ", s.message()));
  }
  const std::optional<random::Pcg64> rng = random::Pcg64::FromRawState(snapshot.rng);
  if (!rng.has_value()) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " snapshot: bad generator state"));
  }
  if (snapshot.elapsed_steps < 0 || snapshot.max_episode_steps < 0) {
    return absl::InvalidArgumentError(absl::StrCat(spec_->id, " snapshot: negative step counter"));
  }
  ReadState(snapshot.state);
  rng_ = *rng;
  elapsed_steps_ = snapshot.elapsed_steps;
  max_episode_steps_ = snapshot.max_episode_steps;
  already_terminated_ = snapshot.already_terminated;
  return absl::OkStatus();
}

}  // namespace xrl::envs
