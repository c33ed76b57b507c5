#include "client/job_client.h"

#include <chrono>

#include "client/grpc_status.h"

namespace xrl::client {

JobClient::JobClient(std::shared_ptr<grpc::Channel> channel, std::string address,
                     int timeout_seconds, std::string token)
    : stub_(v1::JobService::NewStub(channel)),
      address_(std::move(address)),
      timeout_seconds_(timeout_seconds),
      token_(std::move(token)) {}

void JobClient::Prepare(grpc::ClientContext& context) const {
  if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(timeout_seconds_));
}

absl::StatusOr<v1::Job> JobClient::Submit(const v1::JobSpec& spec) {
  grpc::ClientContext context;
  Prepare(context);
  v1::SubmitJobRequest request;
  *request.mutable_spec() = spec;
  v1::Job job;
  if (absl::Status s = FromGrpcStatus(stub_->SubmitJob(&context, request, &job), address_);
      !s.ok()) {
    return s;
  }
  return job;
}

absl::StatusOr<v1::Job> JobClient::Get(const std::string& id, v1::JobView view) {
  grpc::ClientContext context;
  Prepare(context);
  v1::GetJobRequest request;
  request.set_id(id);
  request.set_view(view);
  v1::Job job;
  if (absl::Status s = FromGrpcStatus(stub_->GetJob(&context, request, &job), address_); !s.ok()) {
    return s;
  }
  return job;
}

absl::StatusOr<v1::ListJobsResponse> JobClient::List(const v1::ListJobsRequest& request) {
  grpc::ClientContext context;
  Prepare(context);
  v1::ListJobsResponse response;
  if (absl::Status s = FromGrpcStatus(stub_->ListJobs(&context, request, &response), address_);
      !s.ok()) {
    return s;
  }
  return response;
}

absl::StatusOr<v1::Job> JobClient::Cancel(const std::string& id) {
  grpc::ClientContext context;
  Prepare(context);
  v1::CancelJobRequest request;
  request.set_id(id);
  v1::Job job;
  if (absl::Status s = FromGrpcStatus(stub_->CancelJob(&context, request, &job), address_);
      !s.ok()) {
    return s;
  }
  return job;
}

absl::Status JobClient::Delete(const std::string& id) {
  grpc::ClientContext context;
  Prepare(context);
  v1::DeleteJobRequest request;
  request.set_id(id);
  v1::DeleteJobResponse response;
  return FromGrpcStatus(stub_->DeleteJob(&context, request, &response), address_);
}

absl::StatusOr<v1::Job> JobClient::Watch(const std::string& id,
                                         const std::function<void(const v1::Job&)>& on_update) {
  v1::Job last;
  bool any = false;
  // The server ends a stream after --max-watch-seconds (OK, the job not done); the watch then
  // resumes, skipping versions it has seen, so the caller sees one stream until the job is done.
  while (true) {
    grpc::ClientContext context;
    if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
    v1::WatchJobRequest request;
    request.set_id(id);
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader = stub_->WatchJob(&context, request);
    v1::Job job;
    while (reader->Read(&job)) {
      // A resumed stream starts with the job as it is: already seen unless it has changed.
      if (any && job.version() <= last.version()) continue;
      on_update(job);
      last = job;
      any = true;
    }
    if (absl::Status s = FromGrpcStatus(reader->Finish(), address_); !s.ok()) return s;
    if (any && last.done()) return last;
    if (!any) return absl::UnavailableError("the watch ended without an update");
  }
}

}  // namespace xrl::client
