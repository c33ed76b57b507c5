// A long-running job (google.longrunning.Operation's shape) as the store keeps it: the typed spec,
// state, progress and exactly one of error or result once done.
#ifndef XRL_SERVER_JOB_H_
#define XRL_SERVER_JOB_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "server/job_kind_id.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server {

struct JobRecord {
  std::string id;  // opaque: "j" + 16 lowercase hex digits
  // The spec's case (JobKindOf(spec)); stores keep it as JobKindName text.
  JobKindId kind = JobKindId::kTrain;
  std::string parent;  // the pipeline job that submitted this one, or empty
  v1::JobSpec spec;    // validated, every default filled in
  v1::JobState state = v1::QUEUED;
  double progress = 0.0;  // fraction done, 0..1
  v1::JobMetrics metrics;
  v1::JobResult result;        // set when SUCCEEDED
  std::string error;           // set when FAILED or CANCELLED
  int error_code = 0;          // its absl::StatusCode (google.rpc.Code) value
  int64_t sequence = 0;        // submission order, 1, 2, ... (assigned by the store)
  int64_t create_time_ms = 0;  // Unix epoch milliseconds
  int64_t start_time_ms = 0;
  int64_t end_time_ms = 0;
  int64_t version = 0;  // increases with every change; watchers wait for a larger one
  // Fencing token of the current run: incremented by every claim; writes of a run name it.
  int64_t lease_epoch = 0;

  bool done() const {
    return state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELLED;
  }
};

// "QUEUED", "RUNNING", ...
const std::string& JobStateName(v1::JobState state);

// InvalidArgumentError unless `id` has JobRecord::id's form (so an id can never name a path).
absl::Status ValidateJobId(const std::string& id);

// A fresh random id of that form.
std::string NewJobId();

// Unix epoch milliseconds now.
int64_t NowMs();

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_H_
