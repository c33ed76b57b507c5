#include "server/job_service.h"

#include "absl/strings/str_cat.h"
#include "server/job_runners.h"
#include "server/status_mapping.h"

namespace xrl::server {
namespace {

xrl::v1::JobState ToProto(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return xrl::v1::QUEUED;
    case JobState::kRunning:
      return xrl::v1::RUNNING;
    case JobState::kSucceeded:
      return xrl::v1::SUCCEEDED;
    case JobState::kFailed:
      return xrl::v1::FAILED;
    case JobState::kCancelled:
      return xrl::v1::CANCELLED;
  }
  return xrl::v1::JOB_STATE_UNSPECIFIED;
}

void ToProto(const JobRecord& job, xrl::v1::Job* out) {
  out->set_id(job.id);
  out->set_kind(job.kind);
  out->set_parent(job.parent);
  out->set_state(ToProto(job.state));
  out->set_done(job.done());
  out->set_progress(job.progress);
  out->set_spec_json(job.spec.dump());
  out->set_metrics_json(job.metrics.dump());
  out->set_create_time_ms(job.create_time_ms);
  out->set_start_time_ms(job.start_time_ms);
  out->set_end_time_ms(job.end_time_ms);
  out->set_version(job.version);
  if (job.state == JobState::kSucceeded) {
    out->set_response_json(job.result.dump());
  } else if (job.done()) {
    out->mutable_error()->set_code(job.error_code);
    out->mutable_error()->set_message(job.error);
  }
}

absl::StatusOr<nlohmann::json> ParseJsonObject(const std::string& text, const char* field) {
  if (text.empty()) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": must be a JSON object"));
  }
  return j;
}

// The request's typed spec as the runners' JSON spec.
absl::StatusOr<std::pair<std::string, nlohmann::json>> SpecOf(const xrl::v1::SubmitJobRequest& r) {
  nlohmann::json spec = nlohmann::json::object();
  switch (r.spec_case()) {
    case xrl::v1::SubmitJobRequest::kTrain: {
      absl::StatusOr<nlohmann::json> config =
          ParseJsonObject(r.train().config_json(), "config_json");
      if (!config.ok()) return config.status();
      spec = {{"env_id", r.train().env_id()},
              {"seed", r.train().seed()},
              {"timesteps", r.train().timesteps()},
              {"config", *config}};
      return std::pair{std::string("train"), spec};
    }
    case xrl::v1::SubmitJobRequest::kCollect:
      spec["teacher"] = r.collect().teacher();
      if (r.collect().has_steps()) spec["steps"] = r.collect().steps();
      if (r.collect().has_seed()) spec["seed"] = r.collect().seed();
      return std::pair{std::string("collect"), spec};
    case xrl::v1::SubmitJobRequest::kDistill: {
      absl::StatusOr<nlohmann::json> options =
          ParseJsonObject(r.distill().options_json(), "options_json");
      if (!options.ok()) return options.status();
      spec = *options;
      spec["dataset"] = r.distill().dataset();
      spec["student"] = r.distill().student();
      if (!r.distill().method().empty()) spec["method"] = r.distill().method();
      if (r.distill().has_max_depth()) {
        if (!spec.contains("tree")) spec["tree"] = nlohmann::json::object();
        spec["tree"]["max_depth"] = r.distill().max_depth();
      }
      return std::pair{std::string("distill"), spec};
    }
    case xrl::v1::SubmitJobRequest::kEvaluate:
      spec["policy"] = r.evaluate().policy();
      if (r.evaluate().has_episodes()) spec["episodes"] = r.evaluate().episodes();
      if (r.evaluate().has_seed()) spec["seed"] = r.evaluate().seed();
      return std::pair{std::string("evaluate"), spec};
    case xrl::v1::SubmitJobRequest::kPipeline: {
      const xrl::v1::PipelineSpec& p = r.pipeline();
      spec["env_ids"] = std::vector<std::string>(p.env_ids().begin(), p.env_ids().end());
      spec["seed"] = p.seed();
      spec["timesteps"] = p.timesteps();
      if (p.has_steps()) spec["steps"] = p.steps();
      if (p.has_episodes()) spec["episodes"] = p.episodes();
      if (p.depths_size() > 0) {
        spec["depths"] = std::vector<int>(p.depths().begin(), p.depths().end());
      }
      if (p.has_logreg()) spec["logreg"] = p.logreg();
      if (p.methods_size() > 0) {
        spec["methods"] = std::vector<std::string>(p.methods().begin(), p.methods().end());
      }
      spec["command"] = p.command();
      return std::pair{std::string("pipeline"), spec};
    }
    case xrl::v1::SubmitJobRequest::SPEC_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      "spec: one of train, collect, distill, evaluate or pipeline is required");
}

}  // namespace

grpc::Status GetJobProto(const JobRecord& job, xrl::v1::Job* out) {
  ToProto(job, out);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::SubmitJob(grpc::ServerContext* context,
                                       const xrl::v1::SubmitJobRequest* request,
                                       xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<std::pair<std::string, nlohmann::json>> spec = SpecOf(*request);
  if (!spec.ok()) return ToGrpcStatus(spec.status());
  absl::StatusOr<nlohmann::json> normalized = NormalizeSpec(
      spec->first, spec->second, [this](const std::string& id) { return jobs_->Get(id); });
  if (!normalized.ok()) return ToGrpcStatus(normalized.status());
  absl::StatusOr<JobRecord> job = jobs_->Submit(spec->first, *normalized);
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::GetJob(grpc::ServerContext* context,
                                    const xrl::v1::GetJobRequest* request, xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::ListJobs(grpc::ServerContext* context,
                                      const xrl::v1::ListJobsRequest* request,
                                      xrl::v1::ListJobsResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  const int page_size = request->page_size() == 0 ? 100 : request->page_size();
  if (page_size < 1 || page_size > 1000) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("page_size = ", page_size, " is out of range: allowed 1..1000")));
  }
  int64_t after = 0;
  if (!request->page_token().empty()) {
    try {
      after = std::stoll(request->page_token());
    } catch (const std::exception&) {
      return ToGrpcStatus(absl::InvalidArgumentError("page_token: not a token from ListJobs"));
    }
  }
  for (const JobRecord& job : jobs_->List()) {
    if (job.sequence <= after) continue;
    if (!request->kind().empty() && job.kind != request->kind()) continue;
    if (!request->parent().empty() && job.parent != request->parent()) continue;
    if (request->state() != xrl::v1::JOB_STATE_UNSPECIFIED &&
        ToProto(job.state) != request->state()) {
      continue;
    }
    if (response->jobs_size() == page_size) {
      response->set_next_page_token(std::to_string(after));
      break;
    }
    ToProto(job, response->add_jobs());
    after = job.sequence;
  }
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::WatchJob(grpc::ServerContext* context,
                                      const xrl::v1::GetJobRequest* request,
                                      grpc::ServerWriter<xrl::v1::Job>* writer) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  int64_t sent = -1;
  while (!context->IsCancelled()) {
    if (job->version != sent) {
      xrl::v1::Job message;
      ToProto(*job, &message);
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
                                       const xrl::v1::GetJobRequest* request,
                                       xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Cancel(request->id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, response);
  return grpc::Status::OK;
}

grpc::Status JobServiceImpl::DeleteJob(grpc::ServerContext* context,
                                       const xrl::v1::GetJobRequest* request,
                                       xrl::v1::DeleteJobResponse*) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  // A job whose artifact later jobs refer to stays, so their results remain reproducible.
  for (const JobRecord& other : jobs_->List()) {
    for (const char* field : {"teacher", "dataset", "policy"}) {
      if (other.spec.is_object() && other.spec.value(field, "") == request->id()) {
        return ToGrpcStatus(absl::FailedPreconditionError(
            absl::StrCat("job '", request->id(), "' is used by job ", other.id, " (", field,
                         "); delete that one first")));
      }
    }
  }
  if (absl::Status s = jobs_->Delete(request->id()); !s.ok()) return ToGrpcStatus(s);
  return ToGrpcStatus(artifacts_->Remove(request->id()));
}

}  // namespace xrl::server
