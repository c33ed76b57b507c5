// Upload jobs: datasets that arrived through ArtifactService.UploadDataset. They are recorded as
// SUCCEEDED when the upload ends (JobManager::AddFinished), so the kind has no validate or run.
#include "server/jobs/job_kinds.h"

namespace xrl::server::jobs {

JobKind UploadKind() {
  JobKind kind;
  kind.name = "upload";
  return kind;
}

}  // namespace xrl::server::jobs
