#include "server/jobs/job_kinds.h"

namespace xrl::server::jobs {

void RegisterJobKinds(JobKindRegistry* registry, JobManager* jobs, const ArtifactStore* artifacts,
                      const report::ReportOptions& report_options) {
  registry->Add(TrainKind());
  registry->Add(CollectKind(artifacts));
  registry->Add(DistillKind(artifacts));
  registry->Add(EvaluateKind(artifacts));
  registry->Add(UploadKind());
  registry->Add(ImportKind());
  registry->Add(PipelineKind(jobs, artifacts, report_options));
}

}  // namespace xrl::server::jobs
