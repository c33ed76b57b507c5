// xrl.v1.JobService: validates and converts requests, delegates to the JobManager.
#ifndef XRL_SERVER_JOB_SERVICE_H_
#define XRL_SERVER_JOB_SERVICE_H_

#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/job_manager.h"
#include "xrl/v1/jobs.grpc.pb.h"

namespace xrl::server {

// Fills `out` from `job`; always OK (a helper shared with the artifact service).
grpc::Status GetJobProto(const JobRecord& job, xrl::v1::Job* out);

class JobServiceImpl final : public xrl::v1::JobService::Service {
 public:
  // All three must outlive the service.
  JobServiceImpl(JobManager* jobs, const ArtifactStore* artifacts, const TokenAuth* auth)
      : jobs_(jobs), artifacts_(artifacts), auth_(auth) {}

  grpc::Status SubmitJob(grpc::ServerContext* context, const xrl::v1::SubmitJobRequest* request,
                         xrl::v1::Job* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const xrl::v1::GetJobRequest* request,
                      xrl::v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const xrl::v1::ListJobsRequest* request,
                        xrl::v1::ListJobsResponse* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const xrl::v1::GetJobRequest* request,
                        grpc::ServerWriter<xrl::v1::Job>* writer) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const xrl::v1::GetJobRequest* request,
                         xrl::v1::Job* response) override;
  grpc::Status DeleteJob(grpc::ServerContext* context, const xrl::v1::GetJobRequest* request,
                         xrl::v1::DeleteJobResponse* response) override;

 private:
  JobManager* jobs_;
  const ArtifactStore* artifacts_;
  const TokenAuth* auth_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_SERVICE_H_
