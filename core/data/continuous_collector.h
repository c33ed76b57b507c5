// Behaviour-cloning data collection for continuous actions: runs a policy greedily over
// auto-resetting episodes (Collect's counterpart for rl::ContinuousPolicy).
#ifndef XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_
#define XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_

#include "absl/status/statusor.h"
#include "core/data/collector.h"
#include "core/data/continuous_dataset.h"
#include "core/rl/continuous_policy.h"
#include "core/util/cancel_token.h"

namespace xrl::data {

// Records, for every step, the observation the policy saw, its deterministic (clipped) action,
// the episode index (episode k reset with config.seed + k) and its value estimate when it has one.
// The last episode is cut off after config.steps rows. Checks `cancel` every 1,000 steps.
absl::StatusOr<ContinuousDataset> CollectContinuous(const rl::ContinuousPolicy& policy,
                                                    const CollectConfig& config,
                                                    const util::CancelToken* cancel = nullptr);

}  // namespace xrl::data

#endif  // XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_
