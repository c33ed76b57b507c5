// Distill jobs of continuous-action datasets (regression-tree and linear students, by behaviour
// cloning or DAgger), the counterpart of distill.cc's path for discrete actions. distill.cc
// dispatches here on the dataset's environment.
#ifndef XRL_SERVER_JOBS_CONTINUOUS_DISTILL_H_
#define XRL_SERVER_JOBS_CONTINUOUS_DISTILL_H_

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"

namespace xrl::server::jobs {

// Defined in distill.cc, shared by both action kinds: fills out.spec's `dagger` for a
// METHOD_DAGGER / METHOD_VIPER spec (defaults from the collect job `dataset`, the teacher's
// discount) and adds the teacher to out.refs. INVALID_ARGUMENT for an upload.
absl::Status ValidateDagger(const v1::DistillSpec& in, const JobRecord& dataset,
                            const JobLookup& lookup, ValidatedSpec& out);

// Validates a distill spec whose dataset job `dataset` (already checked: a SUCCEEDED collect or
// upload job) holds float actions. STUDENT_TREE (a regression tree: TreeOptions without the
// classification-only fields) or STUDENT_LINEAR; METHOD_BC or METHOD_DAGGER. INVALID_ARGUMENT
// names the field.
absl::StatusOr<ValidatedSpec> ValidateContinuousDistill(const v1::DistillSpec& in,
                                                        const JobRecord& dataset,
                                                        const JobLookup& lookup);

// Runs a spec ValidateContinuousDistill stored.
absl::StatusOr<JobOutput> RunContinuousDistill(const ArtifactStore& artifacts, const JobRecord& job,
                                               JobContext& ctx);

}  // namespace xrl::server::jobs

#endif  // XRL_SERVER_JOBS_CONTINUOUS_DISTILL_H_
