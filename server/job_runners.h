// The job kinds: spec validation (with defaults filled in) and the runners that call core/.
//
// Specs (JSON; references are ids of earlier SUCCEEDED jobs):
//   train    {"env_id", "seed" (0), "timesteps" (0 = the preset's), "config" ({} PPO overrides)}
//   collect  {"teacher" (a train job), "steps" (10000), "seed" (20000)}
//   distill  {"dataset" (a collect or upload job), "student" ("tree" | "logreg"), "tree" ({}
//             CartOptions), "logreg" ({} LogRegOptions), "method" ("bc" | "dagger" | "viper"),
//             "dagger" ({} imitation::DaggerOptions, dagger/viper only: needs a collect job;
//             defaults: steps_per_iteration and rollout_seed the collect's, gamma the teacher's)}
//   evaluate {"policy" (a train or distill job), "episodes" (100), "seed" (10000)}
// Results: train {"teacher", "env_id", "timesteps", "wall_seconds", "mean_return" (training),
// "curve"}; collect {"dataset", "rows", "episodes", "class_counts"}; distill {"model",
// "student", "method", "train_accuracy", "n_leaves", "depth", "feature_importances", "rules",
// "fit_seconds"; dagger/viper also "rounds", "best_iteration", "aggregated_rows"}; evaluate
// {"mean_return", "std_return", "min_return", "max_return", "returns", "lengths", "solved",
// "reward_threshold", "fidelity" (distilled students: agreement with the teacher on the states
// they visit)}.
#ifndef XRL_SERVER_JOB_RUNNERS_H_
#define XRL_SERVER_JOB_RUNNERS_H_

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/job.h"
#include "server/job_manager.h"

namespace xrl::server {

// Looks up an earlier job by id (the manager's Get).
using JobLookup = std::function<absl::StatusOr<JobRecord>(const std::string& id)>;

// Checks `spec` for `kind` and returns it with defaults filled in. INVALID_ARGUMENT naming the
// field and its range; NOT_FOUND / FAILED_PRECONDITION for a reference to a missing, unfinished or
// wrong-kind job.
absl::StatusOr<nlohmann::json> NormalizeSpec(const std::string& kind, const nlohmann::json& spec,
                                             const JobLookup& lookup);

// Runners for train, collect, distill and evaluate (the pipeline's is in pipeline_runner.h); they
// write artifacts to `artifacts` (which must outlive them) under their own job id.
std::map<std::string, JobRunner> MakeJobRunners(const ArtifactStore* artifacts);

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_RUNNERS_H_
