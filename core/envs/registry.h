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

// Every registered spec, in a fixed order (CartPole-v1, MountainCar-v0, Acrobot-v1). The specs
// live for the whole program; pointers to them stay valid.
const std::vector<EnvSpec>& RegisteredEnvs();

// The spec of `id`, or NotFoundError listing the known ids.
absl::StatusOr<const EnvSpec*> FindEnv(std::string_view id);

// A new instance of `id` with its registered time limit, or NotFoundError listing the known ids.
absl::StatusOr<std::unique_ptr<Env>> MakeEnv(std::string_view id);

}  // namespace xrl::envs

#endif  // XRL_CORE_ENVS_REGISTRY_H_
