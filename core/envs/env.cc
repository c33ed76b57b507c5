#include "core/envs/env.h"

#include <cassert>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"

namespace xrl::envs {

void Env::Reset(std::optional<uint64_t> seed, std::span<float> obs) {
  assert(static_cast<int>(obs.size()) == obs_dim());
  if (seed.has_value()) rng_ = random::Pcg64(*seed);
  DrawInitialState(rng_);
  elapsed_steps_ = 0;
  already_terminated_ = false;
  WriteObservation(obs);
}

StepResult Env::Step(int action, std::span<float> obs) {
  assert(spec_->action_space.Contains(action));
  assert(static_cast<int>(obs.size()) == obs_dim());
  StepResult result = StepDynamics(action, already_terminated_);
  if (result.terminated) already_terminated_ = true;
  ++elapsed_steps_;
  result.truncated = max_episode_steps_ > 0 && elapsed_steps_ >= max_episode_steps_;
  WriteObservation(obs);
  return result;
}

absl::Status Env::ValidateAction(int action) const {
  if (spec_->action_space.Contains(action)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("action ", action, " is out of range for ",
                                                 spec_->id, ": allowed 0..", num_actions() - 1));
}

absl::Status Env::SetState(std::span<const double> state, std::span<float> obs,
                           bool already_terminated) {
  if (static_cast<int>(state.size()) != state_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat("state has ", state.size(), " values; ", spec_->id, " needs ", state_dim()));
  }
  for (size_t i = 0; i < state.size(); ++i) {
    if (!std::isfinite(state[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("state[", i, "] (", spec_->state_names[i], ") is not a finite number"));
    }
  }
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

}  // namespace xrl::envs
