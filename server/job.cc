#include "server/job.h"

#include "absl/strings/str_cat.h"

namespace xrl::server {

const char* JobStateName(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "QUEUED";
    case JobState::kRunning:
      return "RUNNING";
    case JobState::kSucceeded:
      return "SUCCEEDED";
    case JobState::kFailed:
      return "FAILED";
    case JobState::kCancelled:
      return "CANCELLED";
  }
  return "UNKNOWN";
}

nlohmann::json ToJson(const JobRecord& job) {
  return {{"id", job.id},
          {"kind", job.kind},
          {"parent", job.parent},
          {"spec", job.spec},
          {"state", JobStateName(job.state)},
          {"done", job.done()},
          {"progress", job.progress},
          {"metrics", job.metrics},
          {"result", job.result},
          {"error", job.error},
          {"error_code", job.error_code},
          {"sequence", job.sequence},
          {"create_time_ms", job.create_time_ms},
          {"start_time_ms", job.start_time_ms},
          {"end_time_ms", job.end_time_ms},
          {"version", job.version}};
}

absl::StatusOr<JobRecord> JobFromJson(const nlohmann::json& j) {
  JobRecord job;
  try {
    job.id = j.at("id").get<std::string>();
    job.kind = j.at("kind").get<std::string>();
    job.parent = j.value("parent", "");
    job.spec = j.at("spec");
    const std::string state = j.at("state").get<std::string>();
    bool known = false;
    for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                       JobState::kFailed, JobState::kCancelled}) {
      if (state == JobStateName(s)) {
        job.state = s;
        known = true;
      }
    }
    if (!known) return absl::InvalidArgumentError(absl::StrCat("unknown job state '", state, "'"));
    job.progress = j.at("progress").get<double>();
    job.metrics = j.at("metrics");
    job.result = j.at("result");
    job.error = j.at("error").get<std::string>();
    job.error_code = j.value("error_code", 0);
    job.sequence = j.at("sequence").get<int64_t>();
    job.create_time_ms = j.at("create_time_ms").get<int64_t>();
    job.start_time_ms = j.at("start_time_ms").get<int64_t>();
    job.end_time_ms = j.at("end_time_ms").get<int64_t>();
    job.version = j.at("version").get<int64_t>();
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("job record: ", e.what()));
  }
  if (absl::Status s = ValidateJobId(job.id); !s.ok()) return s;
  return job;
}

absl::Status ValidateJobId(const std::string& id) {
  bool ok = id.size() == 17 && id[0] == 'j';
  for (size_t i = 1; ok && i < id.size(); ++i) {
    ok = (id[i] >= '0' && id[i] <= '9') || (id[i] >= 'a' && id[i] <= 'f');
  }
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError("job id must be 'j' followed by 16 lowercase hex digits");
}

}  // namespace xrl::server
