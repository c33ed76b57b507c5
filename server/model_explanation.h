// Explain's and QueryRegions' work, below the RPC layer: why a SUCCEEDED job's model acts as it
// does in one state (with counterfactuals for students), and which leaves of a classification
// tree a box of states reaches. Dispatches once on the job's kind and action space; no gRPC.
#ifndef XRL_SERVER_MODEL_EXPLANATION_H_
#define XRL_SERVER_MODEL_EXPLANATION_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"
#include "xrl/v1/artifacts.pb.h"

namespace xrl::server {

// The decision of job `id` (a train, import or distill job, looked up with `lookup`, which must
// return the full record: a distill job's result holds the feature spreads its counterfactuals
// are scaled by) in `observation`: the action and its path or contributions; counterfactuals for
// discrete-action students. INVALID_ARGUMENT / NOT_FOUND / FAILED_PRECONDITION naming "id" for the
// job, INVALID_ARGUMENT naming "observation" for a state of the wrong size or not finite.
absl::StatusOr<v1::Explanation> ExplainJobDecision(const std::string& id,
                                                   const std::vector<float>& observation,
                                                   const JobLookup& lookup,
                                                   const ArtifactStore& artifacts);

// The leaves of distill job `id`'s classification tree that the box `where` (the region query
// language of core/explain/regions.h) reaches, with the states of its dataset in each; with
// `action`, whether (and where) the box holds a state the tree maps to it. FAILED_PRECONDITION
// for a student that is not a tree or a regression tree; INVALID_ARGUMENT naming "where" or
// "action"; the job errors as ExplainJobDecision.
absl::StatusOr<v1::QueryRegionsResponse> QueryJobRegions(const std::string& id,
                                                         const std::string& where,
                                                         std::optional<int> action,
                                                         const JobLookup& lookup,
                                                         const ArtifactStore& artifacts);

}  // namespace xrl::server

#endif  // XRL_SERVER_MODEL_EXPLANATION_H_
