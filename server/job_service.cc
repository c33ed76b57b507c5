#include "server/job_service.h"

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "server/job_kind.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"

namespace xrl::server {

grpc::Status JobServiceImpl::SubmitJob(grpc::ServerContext* context,
                                       const xrl::v1::SubmitJobRequest* request,
                                       xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Submit(request->spec());
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::GetJob(grpc::ServerContext* context,
                                    const xrl::v1::GetJobRequest* request, xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  if (!xrl::v1::JobView_IsValid(request->view())) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        "view: not a JobView value (JOB_VIEW_UNSPECIFIED, JOB_VIEW_BASIC or JOB_VIEW_FULL)"));
  }
  const bool full = request->view() != xrl::v1::JOB_VIEW_BASIC;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id(), full);
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, full, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::ListJobs(grpc::ServerContext* context,
                                      const xrl::v1::ListJobsRequest* request,
                                      xrl::v1::ListJobsResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  JobFilter filter;
  filter.limit = request->page_size() == 0 ? 100 : request->page_size();
  if (filter.limit < 1 || filter.limit > 1000) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("page_size = ", filter.limit, " is out of range: allowed 1..1000")));
  }
  // A token is what a response wrote: a positive decimal without sign, blanks or leading zeros
  // (so "+1", " 1" and "00001", which SimpleAtoi takes, are not tokens).
  if (!request->page_token().empty() &&
      (!absl::SimpleAtoi(request->page_token(), &filter.after_sequence) ||
       filter.after_sequence < 1 ||
       std::to_string(filter.after_sequence) != request->page_token())) {
    return ToGrpcStatus(
        absl::InvalidArgumentError("page_token: not a next_page_token from ListJobs"));
  }
  if (!xrl::v1::JobState_IsValid(request->state())) {
    return ToGrpcStatus(absl::InvalidArgumentError("state: not a JobState value"));
  }
  // The filters name things that exist in one form only (as the HTTP API refuses them too): a
  // kind that is no kind or a parent that is no job id would only ever match nothing.
  // The kind is parsed here, once: past this point it is a JobKindId.
  std::optional<JobKindId> kind;
  if (!request->kind().empty()) {
    kind = FindJobKind(request->kind());
    if (!kind.has_value()) {
      return ToGrpcStatus(absl::InvalidArgumentError(
          absl::StrCat("kind: must be one of ", JobKindNameList(), " (or empty for any)")));
    }
  }
  if (!request->parent().empty() && !ValidateJobId(request->parent()).ok()) {
    return ToGrpcStatus(
        absl::InvalidArgumentError("parent: not a job id (\"j\" and 16 lowercase hex digits)"));
  }
  if (!xrl::v1::JobView_IsValid(request->view())) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        "view: not a JobView value (JOB_VIEW_UNSPECIFIED, JOB_VIEW_BASIC or JOB_VIEW_FULL)"));
  }
  filter.kind = kind;
  filter.state = request->state();
  filter.parent = request->parent();
  filter.full = request->view() == xrl::v1::JOB_VIEW_FULL;
  filter.max_bytes = kMaxPageBytes;
  absl::StatusOr<JobPage> page = jobs_->List(filter);
  if (!page.ok()) return ToGrpcStatus(page.status());
  for (const JobRecord& job : page->jobs) ToProto(job, filter.full, response->add_jobs());
  if (page->next_after != 0) response->set_next_page_token(std::to_string(page->next_after));
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::WatchJob(grpc::ServerContext* context,
                                      const xrl::v1::WatchJobRequest* request,
                                      grpc::ServerWriter<xrl::v1::Job>* writer) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  const std::string client = WatchAdmission::ClientAddress(context->peer());
  if (absl::Status s = watches_.Acquire(client); !s.ok()) return ToGrpcStatus(s);
  struct Release {
    WatchAdmission* watches;
    const std::string& client;
    ~Release() { watches->Release(client); }
  } release{&watches_, client};
  // Invariant: a stream holds a thread of the server's bounded pool; it gives it back after
  // max_lifetime at the latest (the stream then ends OK with the job not done, and the client
  // watches again, skipping what it has seen: JobClient::Watch).
  const auto end = std::chrono::steady_clock::now() + watches_.limits().max_lifetime;
  int64_t sent = -1;
  while (!context->IsCancelled() && std::chrono::steady_clock::now() < end) {
    if (job->version != sent) {
      xrl::v1::Job message;
      ToProto(*job, /*full=*/true, &message);
      if (!writer->Write(message)) break;  // the client went away
      sent = job->version;
    }
    if (job->done()) break;
    job = jobs_->WaitForChange(request->id(), sent, std::chrono::milliseconds(500));
    if (!job.ok()) return ToGrpcStatus(job.status());
  }
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::CancelJob(grpc::ServerContext* context,
                                       const xrl::v1::CancelJobRequest* request,
                                       xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Cancel(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::DeleteJob(grpc::ServerContext* context,
                                       const xrl::v1::DeleteJobRequest* request,
                                       xrl::v1::DeleteJobResponse*) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  return ToGrpcStatus(jobs_->Delete(request->id()));
}

}  // namespace xrl::server
