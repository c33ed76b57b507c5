// The registered environments: Gymnasium ids, spaces, time limits, thresholds, names.
#ifndef XRL_CORE_ENVS_REGISTRY_H_
#define XRL_CORE_ENVS_REGISTRY_H_

#include <memory>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/env.h"
#include "core/envs/env_spec.h"

namespace xrl::envs {

// The discrete-action environments (the paper's), in a fixed order (CartPole-v1, MountainCar-v0,
// Acrobot-v1). The specs live for the whole program; pointers to them stay valid.
const std::vector<EnvSpec>& RegisteredEnvs();

// The continuous-action environments (Box action spaces), in a fixed order (Pendulum-v1,
// MountainCarContinuous-v0); same lifetime. Kept apart from RegisteredEnvs() so code written for
// discrete actions only ever lists discrete environments.
const std::vector<EnvSpec>& ContinuousEnvs();

// The spec of `id` (discrete or continuous), or InvalidArgumentError listing the known ids: the
// ids are a fixed set, like an enum's values, so an unknown one is bad input wherever it comes
// from (never NOT_FOUND, which is for stored things such as jobs and sessions). Callers that
// handle one kind of action check spec->continuous_actions().
absl::StatusOr<const EnvSpec*> FindEnv(std::string_view id);

// A new instance of `id` (discrete or continuous) with its registered time limit, or
// InvalidArgumentError listing the known ids (as FindEnv).
absl::StatusOr<std::unique_ptr<Env>> MakeEnv(std::string_view id);

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_REGISTRY_H_
