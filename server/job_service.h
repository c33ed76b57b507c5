// xrl.v1.JobService: validates and converts requests, delegates to the JobManager.
#ifndef XRL_SERVER_JOB_SERVICE_H_
#define XRL_SERVER_JOB_SERVICE_H_

#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/job_manager.h"
#include "server/watch_limits.h"
#include "xrl/v1/jobs.grpc.pb.h"

namespace xrl::server {

class JobServiceImpl final : public xrl::v1::JobService::Service {
 public:
  // A ListJobs page holds at most this many bytes of stored jobs (at least one job).
  static constexpr size_t kMaxPageBytes = 4u << 20;

  // All three must outlive the service. `watch` bounds WatchJob streams (resolved:
  // WatchLimits::Resolve); the default suits a server of 256 RPC threads.
  JobServiceImpl(JobManager* jobs, const ArtifactStore* artifacts, const TokenAuth* auth,
                 const WatchLimits& watch = *WatchLimits().Resolve(256))
      : jobs_(jobs), artifacts_(artifacts), auth_(auth), watches_(watch) {}

  grpc::Status SubmitJob(grpc::ServerContext* context, const xrl::v1::SubmitJobRequest* request,
                         xrl::v1::Job* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const xrl::v1::GetJobRequest* request,
                      xrl::v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const xrl::v1::ListJobsRequest* request,
                        xrl::v1::ListJobsResponse* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const xrl::v1::WatchJobRequest* request,
                        grpc::ServerWriter<xrl::v1::Job>* writer) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const xrl::v1::CancelJobRequest* request,
                         xrl::v1::Job* response) override;
  grpc::Status DeleteJob(grpc::ServerContext* context, const xrl::v1::DeleteJobRequest* request,
                         xrl::v1::DeleteJobResponse* response) override;

 private:
  JobManager* jobs_;
  const ArtifactStore* artifacts_;
  const TokenAuth* auth_;
  WatchAdmission watches_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_JOB_SERVICE_H_
