// What code written once for both action kinds (core/rl/action_space.h) needs to know of each:
// the dataset that stores its labels, the form one step's action takes, how many outputs a policy
// or an environment of the kind has, and an act adapter. Evaluation, fidelity and DAgger/VIPER
// are templated on the kind and read these instead of asking "is this continuous?".
#ifndef XRL_CORE_EVAL_ACTION_KIND_H_
#define XRL_CORE_EVAL_ACTION_KIND_H_

#include <concepts>
#include <span>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/data/dataset.h"
#include "core/envs/env.h"
#include "core/rl/action_space.h"

namespace xrl::eval {

template <rl::ActionSpace Space>
struct ActionKind;

template <>
struct ActionKind<rl::Discrete> {
  using Dataset = data::Dataset;
  // One step's action, as a policy returns it and Env::Step takes it.
  using Action = int;
  // "dagger": the kind's name in checkpoints (dagger_checkpoint.h).
  static constexpr std::string_view kDaggerKind = "dagger";

  // The number of actions.
  static int Outputs(const rl::Policy& p) { return p.num_actions(); }
  static int Outputs(const envs::Env& env) { return env.num_actions(); }
  static int Outputs(const Dataset& d) { return d.num_actions; }
  static void SetOutputs(int n, Dataset* d) { d->num_actions = n; }
  // Row i's label, and appending one (the caller appends the row's observation).
  static int Label(const Dataset& d, int i) { return d.actions[i]; }
  static void AddLabel(int action, Dataset* d) { d->actions.push_back(action); }
};

template <>
struct ActionKind<rl::Box> {
  using Dataset = data::ContinuousDataset;
  // A view of action_dim values; valid until the Actor that returned it acts again.
  using Action = std::span<const float>;
  static constexpr std::string_view kDaggerKind = "continuous_dagger";

  // The number of action components.
  static int Outputs(const rl::ContinuousPolicy& p) { return p.action_dim(); }
  static int Outputs(const envs::Env& env) { return env.action_dim(); }
  static int Outputs(const Dataset& d) { return d.action_dim; }
  static void SetOutputs(int n, Dataset* d) { d->action_dim = n; }
  static std::span<const float> Label(const Dataset& d, int i) { return d.action(i); }
  static void AddLabel(std::span<const float> action, Dataset* d) {
    d->actions.insert(d->actions.end(), action.begin(), action.end());
  }
};

template <rl::ActionSpace Space>
using DatasetOf = typename ActionKind<Space>::Dataset;
template <rl::ActionSpace Space>
using ActionOf = typename ActionKind<Space>::Action;

// The kind a policy type (a student model, a teacher) acts in.
template <typename P>
struct SpaceOfPolicy;
template <std::derived_from<rl::Policy> P>
struct SpaceOfPolicy<P> {
  using type = rl::Discrete;
};
template <std::derived_from<rl::ContinuousPolicy> P>
struct SpaceOfPolicy<P> {
  using type = rl::Box;
};
template <typename P>
using SpaceOf = typename SpaceOfPolicy<P>::type;

// Asks a policy of the kind for its action: Act(policy, obs) returns it (for Box a view of this
// actor's own buffer, overwritten by the next Act). Not thread-safe; one per caller.
template <rl::ActionSpace Space>
class Actor;

template <>
class Actor<rl::Discrete> {
 public:
  explicit Actor(int /*outputs*/) {}
  int Act(const rl::Policy& policy, std::span<const float> obs) { return policy.Act(obs); }
};

template <>
class Actor<rl::Box> {
 public:
  // `outputs`: the policy's action_dim().
  explicit Actor(int outputs) : action_(outputs) {}
  std::span<const float> Act(const rl::ContinuousPolicy& policy, std::span<const float> obs) {
    policy.Act(obs, action_);
    return action_;
  }

 private:
  std::vector<float> action_;
};

}  // namespace xrl::eval

#endif  // XRL_CORE_EVAL_ACTION_KIND_H_
