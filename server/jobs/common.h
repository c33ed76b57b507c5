// Helpers the job kinds share: references to earlier jobs and loading their artifacts.
#ifndef XRL_SERVER_JOBS_COMMON_H_
#define XRL_SERVER_JOBS_COMMON_H_

#include <chrono>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/eval/action_kind.h"
#include "core/rl/action_space.h"
#include "core/rl/continuous_policy.h"
#include "core/rl/policy.h"
#include "core/rl/train_checkpoint.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"

namespace xrl::server::jobs {

// `status` with "<field>: " before its message (same code); OK stays OK.
absl::Status Prefixed(const std::string& field, const absl::Status& status);

// A core Validate() error ("max_depth = 99 is out of range: ...") as one naming the proto field
// path ("distill.tree.max_depth = 99 is out of range: ..."): `rename` maps the core field name to
// the path's last part(s) (identity when null). A message of another form gets "<prefix>: ".
absl::Status FieldPath(const std::string& prefix, const absl::Status& status,
                       const std::function<std::string(const std::string&)>& rename = nullptr);

// The SUCCEEDED job `id` of one of `kinds`, referred to by `field`. INVALID_ARGUMENT for an empty
// or malformed id or a wrong kind, NOT_FOUND for an unknown one, FAILED_PRECONDITION while it has
// not succeeded; each message names `field`.
absl::StatusOr<JobRecord> Reference(const JobLookup& lookup, const std::string& field,
                                    const std::string& id,
                                    std::initializer_list<const char*> kinds);

// The kinds whose artifact is a teacher, and the environment of such a job.
inline constexpr std::initializer_list<const char*> kTeacherKinds = {"train", "import"};
std::string TeacherEnvId(const JobRecord& teacher);

// The policy (teacher or student) or dataset job `id` produced, of the action kind `Space`
// (rl::Box: Gaussian PPO teachers, imported ONNX teachers, regression students, float-action
// datasets). DATA_LOSS naming the job when its artifact is not of that form. Instantiated for
// rl::Discrete and rl::Box in common.cc.
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> LoadPolicy(const ArtifactStore& artifacts,
                                                                   const std::string& id);
template <rl::ActionSpace Space = rl::Discrete>
absl::StatusOr<eval::DatasetOf<Space>> LoadDataset(const ArtifactStore& artifacts,
                                                   const std::string& id);

// True when `env_id` is a registered environment with a Box action space. Unknown ids are false:
// callers then take the discrete path, whose own checks name the unknown id as before.
bool IsContinuousEnv(const std::string& env_id);

// The one way a job picks its action space: calls `f` with rl::Box{} for a continuous-action
// environment, else with rl::Discrete{} (whose checks name an unknown id), and returns its result.
template <typename F>
auto OnActionSpace(const std::string& env_id, F&& f) {
  return IsContinuousEnv(env_id) ? f(rl::Box{}) : f(rl::Discrete{});
}

double SecondsSince(std::chrono::steady_clock::time_point start);

// A resumable run's checkpoint hooks (training, DAgger): the context's checkpoint and save hooks,
// `context` = the job's spec (so a checkpoint is only ever used by the job that saved it), and a
// log line when it resumes ("resumed from its checkpoint at N <unit>") or ignores one. `job` and
// `ctx` must outlive the hooks; the context's resume_from is moved out.
rl::TrainCheckpointing CheckpointingOf(const JobRecord& job, JobContext& ctx,
                                       const std::string& unit);

}  // namespace xrl::server::jobs

#endif  // XRL_SERVER_JOBS_COMMON_H_
