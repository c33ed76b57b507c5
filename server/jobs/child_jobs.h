// The child jobs a coordinator job (a pipeline) schedules: each submitted once under a role name,
// reused after a restart when a matching child exists, and reloaded until it is done.
#ifndef XRL_SERVER_JOBS_CHILD_JOBS_H_
#define XRL_SERVER_JOBS_CHILD_JOBS_H_

#include <google/protobuf/repeated_ptr_field.h>

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/job.h"
#include "server/job_manager.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server::jobs {

// Not thread-safe: one coordinator run drives it. `jobs` and `parent` must outlive it.
class ChildJobs {
 public:
  ChildJobs(JobManager* jobs, const JobRecord& parent) : jobs_(jobs), parent_(parent) {}

  // Reads the children submitted before a restart (all of them, page by page), for Ensure.
  absl::Status LoadPrevious();

  // Submits `spec` (validated as the manager validates a submission) as the child for `role`,
  // unless `role` has a child already. A child from before the restart of the same kind and
  // normalised spec that has not FAILED or been CANCELLED is reused instead. An error (prefixed
  // with the role) when the spec is refused or the submission fails.
  absl::Status Ensure(const std::string& role, const std::string& kind, const v1::JobSpec& spec);

  // Reloads every unfinished child (a finished one does not change again). ABORTED naming the
  // child and its role when one is gone, FAILED or CANCELLED (by someone else); INTERNAL when one
  // SUCCEEDED without its kind's result.
  absl::Status Refresh();

  // The child's latest state if it has SUCCEEDED, else null (valid until the next Refresh or
  // Ensure).
  const JobRecord* Succeeded(const std::string& role) const;
  // How many children have SUCCEEDED.
  int succeeded() const;

  // Asks the manager to cancel every child that is not done.
  void CancelUnfinished();

  // Every child, by role, as the pipeline's metrics and result list them.
  void AddTo(google::protobuf::RepeatedPtrField<v1::PipelineChild>* out) const;

 private:
  struct Child {
    std::string kind;
    std::string id;
    JobRecord last;  // its state at the latest look
  };

  JobManager* const jobs_;
  const JobRecord& parent_;
  std::vector<JobRecord> previous_;        // the children found by LoadPrevious
  std::map<std::string, Child> children_;  // by role
};

}  // namespace xrl::server::jobs

#endif  // XRL_SERVER_JOBS_CHILD_JOBS_H_
