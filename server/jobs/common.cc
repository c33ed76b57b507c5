#include "server/jobs/common.h"

#include <spdlog/spdlog.h>

#include <cctype>

#include "absl/strings/str_cat.h"
#include "core/data/dataset_io.h"
#include "core/envs/registry.h"
#include "core/export/saved_policy.h"

namespace xrl::server::jobs {

absl::Status Prefixed(const std::string& field, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(field, ": ", status.message()));
}

absl::Status FieldPath(const std::string& prefix, const absl::Status& status,
                       const std::function<std::string(const std::string&)>& rename) {
  if (status.ok()) return status;
  const absl::string_view message = status.message();
  size_t n = 0;
  while (n < message.size() &&
         (std::isalpha(static_cast<unsigned char>(message[n])) ||
          std::isdigit(static_cast<unsigned char>(message[n])) || message[n] == '_')) {
    ++n;
  }
  if (n == 0 || !(message.substr(n, 3) == " = " || message.substr(n, 2) == ": ")) {
    return Prefixed(prefix, status);
  }
  const std::string field(message.substr(0, n));
  const std::string rest(message.substr(n));
  return absl::Status(status.code(),
                      absl::StrCat(prefix, ".", rename ? rename(field) : field, rest));
}

absl::StatusOr<JobRecord> Reference(const JobLookup& lookup, const std::string& field,
                                    const std::string& id,
                                    std::initializer_list<const char*> kinds) {
  std::string wanted;
  for (const char* k : kinds) absl::StrAppend(&wanted, wanted.empty() ? "" : " or ", k);
  if (id.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": required: the id of a SUCCEEDED ", wanted, " job"));
  }
  if (absl::Status s = ValidateJobId(id); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": '", id, "' is not a job id ('j' and 16 lowercase hex digits)"));
  }
  absl::StatusOr<JobRecord> job = lookup(id);
  if (!job.ok()) return Prefixed(field, job.status());
  bool kind_ok = false;
  for (const char* k : kinds) kind_ok = kind_ok || JobKindName(job->kind) == k;
  if (!kind_ok) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": job ", id, " is a ",
                                                   JobKindName(job->kind), " job; a ", wanted,
                                                   " job is needed"));
  }
  if (job->state != v1::SUCCEEDED) {
    return absl::FailedPreconditionError(absl::StrCat(
        field, ": job ", id, " is ", JobStateName(job->state), "; it must have SUCCEEDED"));
  }
  return job;
}

std::string TeacherEnvId(const JobRecord& teacher) {
  return teacher.kind == JobKindId::kImport ? teacher.spec.teacher_import().env_id()
                                            : teacher.spec.train().env_id();
}

template <rl::ActionSpace Space>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> LoadPolicy(const ArtifactStore& artifacts,
                                                                   const std::string& id) {
  absl::StatusOr<nlohmann::json> saved = artifacts.Read(id);
  if (!saved.ok()) return saved.status();
  absl::StatusOr<std::unique_ptr<typename Space::Policy>> policy =
      exports::SavedPolicyFromJson<Space>(*saved);
  if (!policy.ok()) {
    return absl::DataLossError(absl::StrCat("artifact of job ", id, " is not a valid ",
                                            Space::kContinuous ? "continuous-action " : "",
                                            "policy: ", policy.status().message()));
  }
  return policy;
}

template <rl::ActionSpace Space>
absl::StatusOr<eval::DatasetOf<Space>> LoadDataset(const ArtifactStore& artifacts,
                                                   const std::string& id) {
  absl::StatusOr<nlohmann::json> saved = artifacts.Read(id);
  if (!saved.ok()) return saved.status();
  absl::StatusOr<eval::DatasetOf<Space>> d = data::DatasetFromJson<Space>(*saved);
  if (!d.ok()) {
    return absl::DataLossError(absl::StrCat("artifact of job ", id, " is not a valid ",
                                            Space::kContinuous ? "continuous-action " : "",
                                            "dataset: ", d.status().message()));
  }
  return d;
}

template absl::StatusOr<std::unique_ptr<rl::Policy>> LoadPolicy<rl::Discrete>(const ArtifactStore&,
                                                                              const std::string&);
template absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> LoadPolicy<rl::Box>(
    const ArtifactStore&, const std::string&);
template absl::StatusOr<data::Dataset> LoadDataset<rl::Discrete>(const ArtifactStore&,
                                                                 const std::string&);
template absl::StatusOr<data::ContinuousDataset> LoadDataset<rl::Box>(const ArtifactStore&,
                                                                      const std::string&);

bool IsContinuousEnv(const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  return spec.ok() && (*spec)->continuous_actions();
}

rl::TrainCheckpointing CheckpointingOf(const JobRecord& job, JobContext& ctx,
                                       const std::string& unit) {
  rl::TrainCheckpointing checkpointing;
  checkpointing.resume_from = std::move(ctx.resume_from);
  checkpointing.due = ctx.checkpoint_due;
  checkpointing.save = ctx.save_checkpoint;
  checkpointing.context = job.spec.ShortDebugString();
  checkpointing.on_resume = [&job, unit](const rl::ResumeInfo& info) {
    if (!info.resume_error.ok()) {
      spdlog::warn("job {}: its checkpoint was not used ({}); it runs from the start", job.id,
                   info.resume_error.ToString());
    } else if (info.resumed_timesteps > 0) {
      spdlog::info("job {}: resumed from its checkpoint at {} {}", job.id, info.resumed_timesteps,
                   unit);
    }
  };
  return checkpointing;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace xrl::server::jobs
