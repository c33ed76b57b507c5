// A long-running job (google.longrunning.Operation's shape): its spec, state, progress and
// exactly one of error or result once done.
#ifndef XRL_SERVER_JOB_H_
#define XRL_SERVER_JOB_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::server {

enum class JobState { kQueued = 0, kRunning = 1, kSucceeded = 2, kFailed = 3, kCancelled = 4 };

const char* JobStateName(JobState state);  // "QUEUED", ...

struct JobRecord {
  std::string id;       // opaque: "j" + 16 lowercase hex digits
  std::string kind;     // train | collect | distill | evaluate | pipeline (the runners registered)
  std::string parent;   // the pipeline job that submitted this one, or empty
  nlohmann::json spec;  // kind-specific request, validated before submission
  JobState state = JobState::kQueued;
  double progress = 0.0;                              // fraction done, 0..1
  nlohmann::json metrics = nlohmann::json::object();  // kind-specific progress figures
  nlohmann::json result;                              // set when SUCCEEDED
  std::string error;                                  // set when FAILED or CANCELLED
  int error_code = 0;          // its absl::StatusCode (google.rpc.Code) value
  int64_t sequence = 0;        // submission order, 1, 2, ...
  int64_t create_time_ms = 0;  // Unix epoch milliseconds
  int64_t start_time_ms = 0;
  int64_t end_time_ms = 0;
  int64_t version = 0;  // increases with every change; watchers wait for a larger one

  bool done() const {
    return state == JobState::kSucceeded || state == JobState::kFailed ||
           state == JobState::kCancelled;
  }
};

nlohmann::json ToJson(const JobRecord& job);
absl::StatusOr<JobRecord> JobFromJson(const nlohmann::json& j);

// InvalidArgumentError unless `id` has JobRecord::id's form (so an id can never name a path).
absl::Status ValidateJobId(const std::string& id);

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_H_
