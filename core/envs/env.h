// The environment interface: Gymnasium's reset/step with the TimeLimit wrapper built in.
#ifndef XRL_CORE_ENVS_ENV_H_
#define XRL_CORE_ENVS_ENV_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "core/envs/env_spec.h"
#include "core/random/pcg64.h"

namespace xrl::envs {

// Outcome of one step. `terminated` (an MDP terminal state: do not bootstrap) and `truncated`
// (the time limit: bootstrap from the final observation) are independent and can both be true.
struct StepResult {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

// Everything an environment's future depends on (what Clone copies), as plain values: for
// training checkpoints that must resume bit for bit.
struct EnvSnapshot {
  std::vector<double> state;        // state_dim() values
  std::array<uint64_t, 4> rng{};    // the reset generator, Pcg64::RawState()
  int elapsed_steps = 0;            // since the last reset
  int max_episode_steps = 0;        // the time limit (0: none)
  bool already_terminated = false;  // a step since the last reset returned terminated
};

// One environment instance. The internal state is double; observations are float32 roundings of
// it. Subclasses implement the raw dynamics; this class owns the reset generator and the
// time-limit counter. Not thread-safe; copy with Clone() to use another instance elsewhere.
//
// An injected implementation (an environment served by another process, server/remote_env.h)
// overrides ResetDynamics to receive the seed itself, has no internal state (state_dim() 0), and
// reports a failure of its transport through status(): after a failure, steps return terminated
// so that every loop ends its episode, and callers check status() at episode ends.
class Env {
 public:
  virtual ~Env() = default;

  const EnvSpec& spec() const { return *spec_; }
  int obs_dim() const { return spec_->obs_dim(); }
  int num_actions() const { return spec_->num_actions(); }
  bool continuous_actions() const { return spec_->continuous_actions(); }
  int action_dim() const { return spec_->action_dim(); }
  int state_dim() const { return spec_->state_dim(); }

  // Gymnasium's reset(seed=...): a seed re-creates the generator as numpy does, nullopt keeps
  // drawing from the current one (a never-seeded env starts from the generator of seed 0).
  // Writes the observation to `obs` (obs_dim() entries) and restarts the time-limit counter.
  void Reset(std::optional<uint64_t> seed, std::span<float> obs);

  // Advances one step of a discrete-action environment. Precondition: `action` in
  // [0, num_actions()) (checked by assert; validate untrusted input with ValidateAction). Writes
  // the new observation to `obs`.
  StepResult Step(int action, std::span<float> obs);

  // Advances one step of a continuous-action environment. Precondition: `action` has action_dim()
  // values, none NaN (checked by assert; validate untrusted input with ValidateAction). Values
  // outside action_box are accepted and handled by the dynamics as Gymnasium's are (clipped where
  // Gymnasium clips). Writes the new observation to `obs`.
  StepResult Step(std::span<const float> action, std::span<float> obs);

  // InvalidArgumentError naming the allowed range if `action` is not a valid discrete action
  // (always an error for a continuous-action environment, saying so).
  absl::Status ValidateAction(int action) const;
  // InvalidArgumentError if this environment has discrete actions, or `action` does not have
  // action_dim() values, or one is NaN (Gymnasium does not define NaN actions). Infinite values
  // are accepted: Gymnasium's dynamics define them.
  absl::Status ValidateAction(std::span<const float> action) const;

  // Sets the internal state (state_dim() finite values, each within its spec().state_low ..
  // state_high: an InvalidArgumentError naming the component, the value and the range otherwise,
  // nothing changed) as a reset would: the time-limit counter restarts at 0 and the "already
  // terminated" memory is set to `already_terminated`. The generator is left alone. Writes the
  // matching observation to `obs`.
  absl::Status SetState(std::span<const double> state, std::span<float> obs,
                        bool already_terminated = false);

  // The current internal state, state_dim() values.
  std::vector<double> GetState() const;

  // The environment as it is now; Restore(Save()) on an instance of the same environment makes it
  // behave exactly as this one from here on. Restore refuses (InvalidArgumentError naming the
  // part, nothing changed) a state SetState would refuse, an impossible
  // generator state, or negative counters.
  EnvSnapshot Save() const;
  absl::Status Restore(const EnvSnapshot& snapshot);

  // Steps taken since the last Reset/SetState.
  int elapsed_steps() const { return elapsed_steps_; }
  // Time limit of this instance; 0 disables truncation (Gymnasium's unwrapped env).
  int max_episode_steps() const { return max_episode_steps_; }
  void set_max_episode_steps(int steps) { max_episode_steps_ = steps; }
  // True once a step since the last reset returned terminated.
  bool already_terminated() const { return already_terminated_; }

  // A deep copy: state, generator, counters and limit; stepping either leaves the other alone.
  virtual std::unique_ptr<Env> Clone() const = 0;

  // OK, or the first failure of an injected implementation (the environment's process died, sent
  // a reply of the wrong shape, raised an exception); sticky. Built-in environments never fail.
  virtual absl::Status status() const { return absl::OkStatus(); }

 protected:
  // `spec` must outlive the environment (the registry's specs live for the whole program).
  explicit Env(const EnvSpec& spec)
      : spec_(&spec), rng_(0), max_episode_steps_(spec.max_episode_steps) {}
  Env(const Env&) = default;
  Env& operator=(const Env&) = default;

  // Gymnasium's reset body for `seed` (see Reset): by default re-seeds the generator when a seed
  // is given and calls DrawInitialState with it. Implementations that own their generator
  // elsewhere override this and implement DrawInitialState as a no-op.
  virtual void ResetDynamics(std::optional<uint64_t> seed);
  // Draws a start state from `rng`.
  virtual void DrawInitialState(random::Pcg64& rng) = 0;
  // The raw dynamics. `already_terminated`: an earlier step since reset returned terminated.
  // Returns reward and terminated; truncated is decided by this class. Discrete-action
  // environments override StepDynamics, continuous ones StepContinuousDynamics; the other is never
  // called (Step asserts the kind) and does nothing.
  virtual StepResult StepDynamics(int action, bool already_terminated);
  virtual StepResult StepContinuousDynamics(std::span<const float> action);
  // The observation of the current state.
  virtual void WriteObservation(std::span<float> obs) const = 0;
  virtual void WriteState(std::span<double> state) const = 0;
  // Precondition: state has state_dim() finite entries.
  virtual void ReadState(std::span<const double> state) = 0;

 private:
  // OK when `state` has state_dim() finite values within the spec's ranges; otherwise an
  // InvalidArgumentError naming the first bad component and its range.
  absl::Status CheckState(std::span<const double> state) const;
  // The time-limit and termination bookkeeping shared by both Step forms; writes the observation.
  StepResult FinishStep(StepResult result, std::span<float> obs);

  const EnvSpec* spec_;  // not owned
  random::Pcg64 rng_;
  int elapsed_steps_ = 0;
  int max_episode_steps_;
  bool already_terminated_ = false;
};

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_ENV_H_
