// The job kinds, one module each (train.cc, collect.cc, distill.cc, evaluate.cc, pipeline.cc,
// upload.cc for uploads and teacher imports): each returns its {validate, run} for the registry.
#ifndef XRL_SERVER_JOBS_JOB_KINDS_H_
#define XRL_SERVER_JOBS_JOB_KINDS_H_

#include "core/report/report_builder.h"
#include "server/artifact_store.h"
#include "server/job_kind.h"
#include "server/job_manager.h"

namespace xrl::server::jobs {

// `artifacts` (and `jobs`) must outlive the kinds.
JobKind TrainKind();
JobKind CollectKind(const ArtifactStore* artifacts);
JobKind DistillKind(const ArtifactStore* artifacts);
JobKind EvaluateKind(const ArtifactStore* artifacts);
// Uploads are created by ArtifactService.UploadDataset, never submitted or run.
JobKind UploadKind();
// Teacher imports are created by ArtifactService.ImportTeacher, never submitted or run.
JobKind ImportKind();
// The pipeline submits and watches children through `jobs`.
JobKind PipelineKind(JobManager* jobs, const ArtifactStore* artifacts,
                     report::ReportOptions report_options);

// All of the above.
void RegisterJobKinds(JobKindRegistry* registry, JobManager* jobs, const ArtifactStore* artifacts,
                      const report::ReportOptions& report_options);

}  // namespace xrl::server::jobs

#endif  // XRL_SERVER_JOBS_JOB_KINDS_H_
