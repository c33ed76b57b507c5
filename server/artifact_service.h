// xrl.v1.ArtifactService: dataset upload, teacher import, tree rules, per-decision explanations
// (with counterfactuals), region queries and artifact downloads. Validates, converts and delegates
// to the job manager, the artifact store and core/.
#ifndef XRL_SERVER_ARTIFACT_SERVICE_H_
#define XRL_SERVER_ARTIFACT_SERVICE_H_

#include <string>

#include "server/admission.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/job_manager.h"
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
  // The SUCCEEDED job `id` of one of `kinds` (INVALID_ARGUMENT, NOT_FOUND, FAILED_PRECONDITION
  // naming "id" otherwise).
  absl::StatusOr<JobRecord> SucceededJob(const std::string& id,
                                         std::initializer_list<const char*> kinds) const;
  // GetRules for a distill job of a continuous-action environment: a regression tree's rules in
  // json, text or dot; FAILED_PRECONDITION for other students and formats.
  grpc::Status RegressionRules(const JobRecord& job, const std::string& format,
                               xrl::v1::GetRulesResponse* response) const;
  // UploadDataset's end for a continuous-action environment: float actions.
  grpc::Status UploadContinuous(const std::string& env_id, const std::string& csv,
                                xrl::v1::Job* response);

  JobManager* jobs_;
  const ArtifactStore* artifacts_;
  const TokenAuth* auth_;
  const AdmissionLimits limits_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ARTIFACT_SERVICE_H_
