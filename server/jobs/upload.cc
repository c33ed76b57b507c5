// Upload jobs: datasets that arrived through ArtifactService.UploadDataset; import jobs: teachers
// that arrived through ArtifactService.ImportTeacher. Both are recorded as SUCCEEDED when the
// upload ends (JobManager::AddFinished), so the kinds have no validate or run.
#include "server/jobs/job_kinds.h"

namespace xrl::server::jobs {

JobKind UploadKind() {
  JobKind kind;
  kind.id = JobKindId::kUpload;
  return kind;
}

JobKind ImportKind() {
  JobKind kind;
  kind.id = JobKindId::kImport;
  return kind;
}

}  // namespace xrl::server::jobs
