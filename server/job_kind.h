// What each job kind contributes (one module per kind under server/jobs/): how its spec is
// validated and how it runs. The manager looks kinds up in a JobKindRegistry.
#ifndef XRL_SERVER_JOB_KIND_H_
#define XRL_SERVER_JOB_KIND_H_

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/util/cancel_token.h"
#include "server/job.h"

namespace xrl::server {

// What a run gets: the cancel token to poll (return CancelledError once it is set) and a progress
// reporter (fraction 0..1 and the kind's metrics; cheap, call it as often as useful; thread-safe).
// Kinds that can resume (training) also get the checkpoint an earlier run of the job saved
// (empty: none, or checkpoints are off), `checkpoint_due` (true once the server's checkpoint
// interval has passed since the run started or last saved) and `save_checkpoint` (replaces the
// job's checkpoint; an error means the run lost its claim and must stop). Both null when the
// server takes no checkpoints.
struct JobContext {
  const util::CancelToken& cancel;
  std::function<void(double progress, const v1::JobMetrics& metrics)> report;
  std::string resume_from = {};
  std::function<bool()> checkpoint_due = nullptr;
  std::function<absl::Status(std::string bytes)> save_checkpoint = nullptr;
};

// What a run produces: its typed result and, for kinds that make one, the artifact (the model,
// dataset or report bundle, as the bytes a download returns). The store commits both with the
// job's end, in one transaction.
struct JobOutput {
  JobOutput() = default;
  // A result without an artifact (evaluations make none).
  JobOutput(v1::JobResult r) : result(std::move(r)) {}  // NOLINT(google-explicit-constructor)
  JobOutput(v1::JobResult r, std::string a) : result(std::move(r)), artifact(std::move(a)) {}

  v1::JobResult result;
  std::optional<std::string> artifact;
};

// A spec with every default filled in, and the ids of the jobs whose artifacts it reads.
struct ValidatedSpec {
  v1::JobSpec spec;
  std::vector<std::string> refs;
};

// Looks an earlier job up by id (without its result).
using JobLookup = std::function<absl::StatusOr<JobRecord>(const std::string& id)>;

struct JobKind {
  JobKindId id;  // the JobSpec case it runs
  // Kinds that only coordinate other jobs (pipelines) run on their own threads, so waiting for
  // their children never takes a worker.
  bool coordinator = false;
  // Checks the spec (INVALID_ARGUMENT naming the field and its range; NOT_FOUND or
  // FAILED_PRECONDITION for a missing, unfinished or wrong-kind reference) and fills defaults.
  // Null for kinds the server creates itself (uploads): submitting one is INVALID_ARGUMENT.
  std::function<absl::StatusOr<ValidatedSpec>(const v1::JobSpec& spec, const JobLookup& lookup)>
      validate;
  // Runs a validated job on a worker thread and returns its output. Null with `validate`.
  std::function<absl::StatusOr<JobOutput>(const JobRecord& job, JobContext& context)> run;
};

// The kinds the server runs. Filled before the manager starts; read-only (and thread-safe)
// afterwards.
class JobKindRegistry {
 public:
  void Add(JobKind kind) { kinds_[kind.id] = std::move(kind); }
  // Null for a kind that was not added.
  const JobKind* Find(JobKindId id) const {
    auto it = kinds_.find(id);
    return it == kinds_.end() ? nullptr : &it->second;
  }
  // JobKindNames of the runnable kinds whose `coordinator` is as given, sorted (the text stores
  // match claimed rows on).
  std::vector<std::string> Names(bool coordinator) const {
    std::vector<std::string> out;
    for (const auto& [id, kind] : kinds_) {
      if (kind.coordinator == coordinator && kind.run) out.push_back(JobKindName(id));
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::map<JobKindId, JobKind> kinds_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_KIND_H_
