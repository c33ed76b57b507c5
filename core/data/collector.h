// Behaviour-cloning data collection, one routine for both action kinds: runs a policy greedily
// over auto-resetting episodes.
#ifndef XRL_CORE_DATA_COLLECTOR_H_
#define XRL_CORE_DATA_COLLECTOR_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/action_space.h"
#include "core/util/cancel_token.h"

namespace xrl::data {

struct CollectConfig {
  // Environment steps to record, 1..10,000,000 (the paper's budget: 10,000).
  int steps = 10000;
  // Episode k is reset with seed + k (Gymnasium-compatible), the reference datasets' scheme.
  uint64_t seed = 20000;

  absl::Status Validate() const;
};

// Records, for every step, the observation the policy saw, its deterministic action (Box: as the
// policy returns it, clipped), the episode index and, for discrete actions, the policy's action
// probabilities; also its value estimate when it has one. The last episode is cut off after
// `steps` rows. Checks `cancel` every 1,000 steps. InvalidArgumentError when the policy's shapes
// or action kind do not fit its environment.
template <rl::ActionSpace Space>
absl::StatusOr<DatasetOf<Space>> Collect(const typename Space::Policy& policy,
                                         const CollectConfig& config,
                                         const util::CancelToken* cancel = nullptr);

// Collect with the action kind taken from the policy's interface.
inline absl::StatusOr<Dataset> Collect(const rl::Policy& policy, const CollectConfig& config,
                                       const util::CancelToken* cancel = nullptr) {
  return Collect<rl::Discrete>(policy, config, cancel);
}
inline absl::StatusOr<ContinuousDataset> Collect(const rl::ContinuousPolicy& policy,
                                                 const CollectConfig& config,
                                                 const util::CancelToken* cancel = nullptr) {
  return Collect<rl::Box>(policy, config, cancel);
}

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_COLLECTOR_H_
