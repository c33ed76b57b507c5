// xrl.v1.ArtifactService: dataset upload, teacher import, tree rules, per-decision explanations
// (with counterfactuals), region queries and artifact downloads. The RPC layer only: it checks the
// token, converts and delegates to the units that do the work (upload_job.h, rules_export.h,
// model_explanation.h), the job manager and the artifact store; statuses map in status_mapping.h.
#ifndef XRL_SERVER_ARTIFACT_SERVICE_H_
#define XRL_SERVER_ARTIFACT_SERVICE_H_

#include <string>

#include "server/admission.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/job_manager.h"
#include "server/upload_job.h"
#include "xrl/v1/artifacts.grpc.pb.h"

namespace xrl::server {

class ArtifactServiceImpl final : public xrl::v1::ArtifactService::Service {
 public:
  // All three must outlive the service. An upload (dataset or teacher) is refused with
  // RESOURCE_EXHAUSTED as soon as its received bytes pass limits.max_upload_bytes, so no more
  // than that is ever buffered; an unknown env_id is refused at the first chunk.
  ArtifactServiceImpl(JobManager* jobs, const ArtifactStore* artifacts, const TokenAuth* auth,
                      const AdmissionLimits& limits = {})
      : jobs_(jobs), artifacts_(artifacts), auth_(auth), limits_(limits) {}

  grpc::Status UploadDataset(grpc::ServerContext* context,
                             grpc::ServerReader<xrl::v1::UploadDatasetChunk>* reader,
                             xrl::v1::Job* response) override;
  grpc::Status ImportTeacher(grpc::ServerContext* context,
                             grpc::ServerReader<xrl::v1::ImportTeacherChunk>* reader,
                             xrl::v1::Job* response) override;
  grpc::Status GetRules(grpc::ServerContext* context, const xrl::v1::GetRulesRequest* request,
                        xrl::v1::GetRulesResponse* response) override;
  grpc::Status Explain(grpc::ServerContext* context, const xrl::v1::ExplainRequest* request,
                       xrl::v1::ExplainResponse* response) override;
  grpc::Status DownloadArtifact(grpc::ServerContext* context,
                                const xrl::v1::DownloadArtifactRequest* request,
                                grpc::ServerWriter<xrl::v1::ArtifactChunk>* writer) override;
  grpc::Status QueryRegions(grpc::ServerContext* context,
                            const xrl::v1::QueryRegionsRequest* request,
                            xrl::v1::QueryRegionsResponse* response) override;

 private:
  // Looks a job up for the units below (with its result when `full`).
  JobLookup Lookup(bool full) const;
  // Stores a finished upload job and answers with it.
  grpc::Status Store(const absl::StatusOr<UploadJob>& upload, xrl::v1::Job* response);

  JobManager* jobs_;
  const ArtifactStore* artifacts_;
  const TokenAuth* auth_;
  const AdmissionLimits limits_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ARTIFACT_SERVICE_H_
