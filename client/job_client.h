// Client library for xrl.v1.JobService: one method per RPC, errors as absl::Status.
#ifndef XRL_CLIENT_JOB_CLIENT_H_
#define XRL_CLIENT_JOB_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "xrl/v1/jobs.grpc.pb.h"

namespace xrl::client {

// Thread-compatible; the channel may be shared.
class JobClient {
 public:
  // `address` is only used in error messages; every call but Watch gets `timeout_seconds` as
  // deadline; `token` is sent as "authorization: Bearer <token>" when not empty.
  JobClient(std::shared_ptr<grpc::Channel> channel, std::string address, int timeout_seconds,
            std::string token = "");

  absl::StatusOr<v1::Job> Submit(const v1::JobSpec& spec);
  absl::StatusOr<v1::Job> Get(const std::string& id, v1::JobView view = v1::JOB_VIEW_FULL);
  // One page; ListAllJobs (job_pages.h) follows the tokens.
  absl::StatusOr<v1::ListJobsResponse> List(const v1::ListJobsRequest& request);
  absl::StatusOr<v1::Job> Cancel(const std::string& id);
  absl::Status Delete(const std::string& id);
  // Streams the job's updates (full view) to `on_update` until it is done; returns the last
  // one. No deadline: a watch lasts as long as the job.
  absl::StatusOr<v1::Job> Watch(const std::string& id,
                                const std::function<void(const v1::Job&)>& on_update);

 private:
  void Prepare(grpc::ClientContext& context) const;

  std::unique_ptr<v1::JobService::Stub> stub_;
  std::string address_;
  int timeout_seconds_;
  std::string token_;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_JOB_CLIENT_H_
