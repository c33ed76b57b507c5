// Helpers the job kinds share: references to earlier jobs and loading their artifacts.
#ifndef XRL_SERVER_JOBS_COMMON_H_
#define XRL_SERVER_JOBS_COMMON_H_

#include <chrono>
#include <initializer_list>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/policy.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"

namespace xrl::server::jobs {

// `status` with "<field>: " before its message (same code); OK stays OK.
absl::Status Prefixed(const std::string& field, const absl::Status& status);

// The SUCCEEDED job `id` of one of `kinds`, referred to by `field`. INVALID_ARGUMENT for an empty
// or malformed id or a wrong kind, NOT_FOUND for an unknown one, FAILED_PRECONDITION while it has
// not succeeded; each message names `field`.
absl::StatusOr<JobRecord> Reference(const JobLookup& lookup, const std::string& field,
                                    const std::string& id,
                                    std::initializer_list<const char*> kinds);

// The policy (teacher or student) or dataset a job produced.
absl::StatusOr<std::unique_ptr<rl::Policy>> LoadPolicy(const ArtifactStore& artifacts,
                                                       const std::string& id);
absl::StatusOr<data::Dataset> LoadDataset(const ArtifactStore& artifacts, const std::string& id);

double SecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace xrl::server::jobs

#endif  // XRL_SERVER_JOBS_COMMON_H_
