#include "server/artifact_service.h"

#include <fstream>

#include "absl/strings/str_cat.h"
#include "core/data/dataset_io.h"
#include "core/envs/registry.h"
#include "core/explain/counterfactual.h"
#include "core/explain/decision_explanation.h"
#include "core/explain/regions.h"
#include "core/explain/tree_export.h"
#include "core/export/c_export.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_policy.h"
#include "core/export/student_export.h"
#include "core/export/teacher_export.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/policy_file.h"
#include "core/students/tree.h"
#include "server/csv_row_counter.h"
#include "server/jobs/common.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"

namespace xrl::server {
namespace {

// OK for a registered environment; INVALID_ARGUMENT naming env_id (and listing the known ids)
// otherwise, as everywhere else.
absl::Status CheckEnvId(const std::string& env_id) {
  if (env_id.empty()) return absl::InvalidArgumentError("env_id: required");
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(env_id);
  if (!env.ok())
    return absl::InvalidArgumentError(absl::StrCat("env_id: ", env.status().message()));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<JobRecord> ArtifactServiceImpl::SucceededJob(
    const std::string& id, std::initializer_list<const char*> kinds) const {
  return jobs::Reference([this](const std::string& ref) { return jobs_->Get(ref, false); }, "id",
                         id, kinds);
}

grpc::Status ArtifactServiceImpl::UploadContinuous(const std::string& env_id,
                                                   const std::string& csv, xrl::v1::Job* response) {
  absl::StatusOr<data::ContinuousDataset> d = data::ParseContinuousCsv(csv, env_id);
  if (!d.ok()) return ToGrpcStatus(d.status());
  if (absl::Status s = AdmitUploadRows("data", d->size(), limits_); !s.ok()) {
    return ToGrpcStatus(s);
  }
  xrl::v1::JobSpec spec;
  spec.mutable_upload()->set_env_id(env_id);
  spec.mutable_upload()->set_bytes(static_cast<int64_t>(csv.size()));
  absl::StatusOr<JobRecord> job =
      jobs_->AddFinished(spec, [&](const std::string& id) -> absl::StatusOr<JobOutput> {
        JobOutput out;
        out.artifact = data::ContinuousDatasetToJson(*d).dump();
        xrl::v1::DatasetResult* r = out.result.mutable_upload();
        r->set_dataset(id);
        r->set_rows(d->size());
        r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
        return out;
      });
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::UploadDataset(
    grpc::ServerContext* context, grpc::ServerReader<xrl::v1::UploadDatasetChunk>* reader,
    xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  xrl::v1::UploadDatasetChunk chunk;
  std::string env_id;
  std::string csv;
  CsvRowCounter rows;
  bool first = true;
  while (reader->Read(&chunk)) {
    if (first) {
      // The environment is checked before any data is kept: an unknown one costs no buffering.
      env_id = chunk.env_id();
      if (absl::Status s = CheckEnvId(env_id); !s.ok()) return ToGrpcStatus(s);
    }
    first = false;
    const int64_t received = static_cast<int64_t>(csv.size() + chunk.data().size());
    if (absl::Status s = AdmitUploadBytes("data", received, limits_); !s.ok()) {
      return ToGrpcStatus(s);
    }
    // Rows are counted as they arrive: an upload past --max-dataset-rows stops here, before the
    // rest is buffered or parsed.
    rows.Add(chunk.data());
    if (absl::Status s = AdmitUploadRows("data", rows.rows(), limits_); !s.ok()) {
      return ToGrpcStatus(s);
    }
    csv += chunk.data();
  }
  if (first) return ToGrpcStatus(absl::InvalidArgumentError("env_id: required"));
  if (jobs::IsContinuousEnv(env_id)) return UploadContinuous(env_id, csv, response);
  absl::StatusOr<data::Dataset> d = data::ParseCsv(csv, env_id);
  if (!d.ok()) return ToGrpcStatus(d.status());
  if (absl::Status s = AdmitUploadRows("data", d->size(), limits_); !s.ok()) {
    return ToGrpcStatus(s);
  }
  xrl::v1::JobSpec spec;
  spec.mutable_upload()->set_env_id(env_id);
  spec.mutable_upload()->set_bytes(static_cast<int64_t>(csv.size()));
  absl::StatusOr<JobRecord> job =
      jobs_->AddFinished(spec, [&](const std::string& id) -> absl::StatusOr<JobOutput> {
        JobOutput out;
        out.artifact = data::DatasetToJson(*d).dump();
        xrl::v1::DatasetResult* r = out.result.mutable_upload();
        r->set_dataset(id);
        r->set_rows(d->size());
        r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
        for (int64_t n : d->ClassCounts()) r->add_class_counts(n);
        return out;
      });
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

namespace {

exports::VecNormalize FromProto(const xrl::v1::VecNormalizeStats& in) {
  exports::VecNormalize n;
  n.mean.assign(in.mean().begin(), in.mean().end());
  n.var.assign(in.var().begin(), in.var().end());
  if (in.has_clip_obs()) n.clip_obs = in.clip_obs();
  if (in.has_epsilon()) n.epsilon = in.epsilon();
  return n;
}

}  // namespace

grpc::Status ArtifactServiceImpl::ImportTeacher(
    grpc::ServerContext* context, grpc::ServerReader<xrl::v1::ImportTeacherChunk>* reader,
    xrl::v1::Job* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  xrl::v1::ImportTeacherChunk chunk;
  xrl::v1::ImportTeacherChunk first;
  std::string bytes;
  bool is_first = true;
  while (reader->Read(&chunk)) {
    if (is_first) {
      if (absl::Status s = CheckEnvId(chunk.env_id()); !s.ok()) return ToGrpcStatus(s);
    }
    const int64_t received = static_cast<int64_t>(bytes.size() + chunk.data().size());
    if (absl::Status s = AdmitUploadBytes("data", received, limits_); !s.ok()) {
      return ToGrpcStatus(s);
    }
    if (received > exports::kMaxOnnxPolicyBytes) {
      return ToGrpcStatus(absl::ResourceExhaustedError(
          absl::StrCat("data: the model exceeds ", exports::kMaxOnnxPolicyBytes >> 20, " MiB")));
    }
    bytes += chunk.data();
    if (is_first) {
      chunk.clear_data();
      first = chunk;
    }
    is_first = false;
  }
  if (is_first) return ToGrpcStatus(absl::InvalidArgumentError("env_id: required"));
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(first.env_id());
  if (!env.ok()) return ToGrpcStatus(env.status());
  exports::OnnxPolicyOptions options;
  options.output = first.output();
  absl::StatusOr<exports::OnnxOutputKind> kind =
      exports::ParseOnnxOutputKind(first.output_kind().empty() ? "auto" : first.output_kind());
  if (!kind.ok()) return ToGrpcStatus(kind.status());
  options.output_kind = *kind;
  if (first.has_obs_norm()) options.obs_norm = FromProto(first.obs_norm());
  // A discrete teacher (OnnxPolicy) or, for a Box action space, a continuous one; the same
  // saved form, spec and result (num_actions or action_dim).
  std::optional<exports::OnnxPolicy> discrete;
  std::optional<exports::OnnxContinuousPolicy> continuous;
  if ((*env)->continuous_actions()) {
    absl::StatusOr<exports::OnnxContinuousPolicy> p =
        exports::OnnxContinuousPolicy::FromBytes(bytes, **env, std::move(options));
    if (!p.ok()) return ToGrpcStatus(p.status());
    continuous = *std::move(p);
  } else {
    absl::StatusOr<exports::OnnxPolicy> p =
        exports::OnnxPolicy::FromBytes(bytes, **env, std::move(options));
    if (!p.ok()) return ToGrpcStatus(p.status());
    discrete = *std::move(p);
  }
  xrl::v1::JobSpec spec;
  xrl::v1::TeacherImportSpec* s = spec.mutable_teacher_import();
  s->set_env_id(first.env_id());
  s->set_bytes(static_cast<int64_t>(bytes.size()));
  s->set_output(discrete ? discrete->output() : continuous->output());
  s->set_output_kind(exports::OnnxOutputKindName(discrete ? discrete->output_kind()
                                                          : continuous->output_kind()));
  s->set_obs_norm(discrete ? discrete->obs_norm().has_value()
                           : continuous->obs_norm().has_value());
  absl::StatusOr<JobRecord> job =
      jobs_->AddFinished(spec, [&](const std::string& id) -> absl::StatusOr<JobOutput> {
        JobOutput out;
        out.artifact = (discrete ? discrete->ToJson() : continuous->ToJson()).dump();
        xrl::v1::TeacherImportResult* r = out.result.mutable_teacher_import();
        r->set_teacher(id);
        r->set_env_id(first.env_id());
        if (discrete) r->set_num_actions(discrete->num_actions());
        if (continuous) r->set_action_dim(continuous->action_dim());
        return out;
      });
  if (!job.ok()) return ToGrpcStatus(job.status());
  ToProto(*job, /*full=*/true, response);
  return grpc::Status::OK;
}

namespace {

// GetRules for the model formats (onnx, c). Precondition: the job is a SUCCEEDED distill job of a
// tree or logistic regression, `artifact` its saved model.
grpc::Status ExportModel(const JobRecord& job, const nlohmann::json& artifact,
                         exports::ExportFormat format, const xrl::v1::GetRulesRequest* request,
                         xrl::v1::GetRulesResponse* response) {
  absl::StatusOr<std::unique_ptr<rl::Policy>> student = students::PolicyFromJson(artifact);
  const std::string c_name =
      request->c_name().empty()
          ? exports::CName(absl::StrCat(job.spec.distill().env_id(), "_",
                                        StudentName(job.spec.distill().student())))
          : request->c_name();
  absl::StatusOr<std::string> bytes =
      student.ok() ? exports::ExportStudent(**student, format, c_name) : student.status();
  if (!bytes.ok()) {
    return ToGrpcStatus(absl::DataLossError(absl::StrCat(
        "artifact of job ", job.id, " cannot be exported: ", bytes.status().message())));
  }
  response->set_format(request->format());
  if (format == exports::ExportFormat::kOnnx) {
    response->set_data(*std::move(bytes));
  } else {
    response->set_content(*std::move(bytes));
  }
  return grpc::Status::OK;
}

// GetRules "onnx" of a train job: the teacher in the op subset ImportTeacher reads.
grpc::Status ExportTeacher(const JobRecord& job, const nlohmann::json& artifact,
                           xrl::v1::GetRulesResponse* response) {
  absl::StatusOr<rl::PpoTeacher> teacher = rl::PpoTeacher::FromJson(artifact);
  absl::StatusOr<std::string> bytes =
      teacher.ok() ? exports::TeacherToOnnx(*teacher) : teacher.status();
  if (!bytes.ok()) {
    return ToGrpcStatus(absl::DataLossError(absl::StrCat(
        "artifact of job ", job.id, " cannot be exported: ", bytes.status().message())));
  }
  response->set_format("onnx");
  response->set_data(*std::move(bytes));
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ArtifactServiceImpl::RegressionRules(const JobRecord& job, const std::string& format,
                                                  xrl::v1::GetRulesResponse* response) const {
  const xrl::v1::Student student = job.spec.distill().student();
  if (student != xrl::v1::STUDENT_TREE) {
    return ToGrpcStatus(absl::FailedPreconditionError(absl::StrCat(
        "id: job ", job.id, " distilled a ", StudentName(student),
        " student, which has no rules (only trees do; its coefficients are in the job's result)")));
  }
  if (format != "json" && format != "text" && format != "dot") {
    return ToGrpcStatus(absl::FailedPreconditionError(
        absl::StrCat("format: '", format, "' exports discrete-action students only; job ", job.id,
                     "'s regression tree has json, text and dot")));
  }
  absl::StatusOr<nlohmann::json> artifact = artifacts_->Read(job.id);
  if (!artifact.ok()) return ToGrpcStatus(artifact.status());
  absl::StatusOr<students::RegressionTree> tree = students::RegressionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return ToGrpcStatus(absl::DataLossError(absl::StrCat(
        "artifact of job ", job.id, " is not a valid regression tree: ", tree.status().message())));
  }
  response->set_format(format);
  if (format == "json") response->set_content(explain::TreeRulesJson(*tree).dump(2));
  if (format == "text") {
    response->set_content(explain::TreeRulesText(*tree, 6, /*action_names=*/true));
  }
  if (format == "dot") response->set_content(explain::TreeDot(*tree));
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::GetRules(grpc::ServerContext* context,
                                           const xrl::v1::GetRulesRequest* request,
                                           xrl::v1::GetRulesResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  const std::string format = request->format().empty() ? "json" : request->format();
  const bool rules = format == "json" || format == "text" || format == "dot";
  const absl::StatusOr<exports::ExportFormat> model_format = exports::ParseExportFormat(format);
  if (!rules && !model_format.ok()) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("format: '", format, "' is not one of: json, text, dot, onnx, c")));
  }
  if (!request->c_name().empty()) {
    if (format != "c") {
      return ToGrpcStatus(absl::InvalidArgumentError(
          absl::StrCat("c_name: only for format 'c', not '", format, "'")));
    }
    if (absl::Status s = exports::ValidateCName(request->c_name()); !s.ok()) {
      return ToGrpcStatus(jobs::Prefixed("c_name", s));
    }
  }
  if (format == "onnx") {
    absl::StatusOr<JobRecord> teacher = SucceededJob(request->id(), {"train"});
    if (teacher.ok()) {
      absl::StatusOr<nlohmann::json> artifact = artifacts_->Read(request->id());
      if (!artifact.ok()) return ToGrpcStatus(artifact.status());
      return ExportTeacher(*teacher, *artifact, response);
    }
  }
  absl::StatusOr<JobRecord> job = SucceededJob(request->id(), {"distill"});
  if (!job.ok()) return ToGrpcStatus(job.status());
  const xrl::v1::Student student = job->spec.distill().student();
  if (jobs::IsContinuousEnv(job->spec.distill().env_id())) {
    return RegressionRules(*job, format, response);
  }
  if (rules && student != xrl::v1::STUDENT_TREE) {
    return ToGrpcStatus(absl::FailedPreconditionError(
        absl::StrCat("id: job ", request->id(), " distilled a ", StudentName(student),
                     " student, which has no rules (only trees do; onnx and c export it)")));
  }
  if (!rules && student != xrl::v1::STUDENT_TREE && student != xrl::v1::STUDENT_LOGREG) {
    return ToGrpcStatus(absl::FailedPreconditionError(
        absl::StrCat("id: job ", request->id(), " distilled a ", StudentName(student),
                     " student; onnx and c export trees and logistic regressions")));
  }
  absl::StatusOr<nlohmann::json> artifact = artifacts_->Read(request->id());
  if (!artifact.ok()) return ToGrpcStatus(artifact.status());
  if (!rules) return ExportModel(*job, *artifact, *model_format, request, response);
  absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return ToGrpcStatus(absl::DataLossError(absl::StrCat(
        "artifact of job ", request->id(), " is not a valid tree: ", tree.status().message())));
  }
  response->set_format(format);
  if (format == "json") response->set_content(explain::TreeRulesJson(*tree).dump(2));
  if (format == "text") response->set_content(explain::TreeRulesText(*tree, 6, true));
  if (format == "dot") response->set_content(explain::TreeDot(*tree));
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::Explain(grpc::ServerContext* context,
                                          const xrl::v1::ExplainRequest* request,
                                          xrl::v1::ExplainResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = SucceededJob(request->id(), {"train", "import", "distill"});
  if (!job.ok()) return ToGrpcStatus(job.status());
  const std::string env_id =
      job->kind == "distill" ? job->spec.distill().env_id() : jobs::TeacherEnvId(*job);
  if (jobs::IsContinuousEnv(env_id)) {
    // Continuous actions: the action value and the path or contributions; no counterfactuals.
    absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> policy =
        jobs::LoadContinuousPolicy(*artifacts_, job->id);
    if (!policy.ok()) return ToGrpcStatus(policy.status());
    const std::vector<float> obs(request->observation().begin(), request->observation().end());
    absl::StatusOr<explain::ContinuousDecisionExplanation> explanation =
        explain::ExplainDecision(**policy, obs);
    if (!explanation.ok()) {
      return ToGrpcStatus(jobs::Prefixed("observation", explanation.status()));
    }
    *response->mutable_explanation() = ToProto(*explanation);
    return grpc::Status::OK;
  }
  absl::StatusOr<std::unique_ptr<rl::Policy>> policy = jobs::LoadPolicy(*artifacts_, job->id);
  if (!policy.ok()) return ToGrpcStatus(policy.status());
  const std::vector<float> obs(request->observation().begin(), request->observation().end());
  absl::StatusOr<explain::DecisionExplanation> explanation =
      explain::ExplainDecision(**policy, obs);
  if (!explanation.ok()) return ToGrpcStatus(jobs::Prefixed("observation", explanation.status()));
  *response->mutable_explanation() = ToProto(*explanation);
  if (job->kind == "distill") {
    // Students: counterfactuals scaled by the training data's spread (recorded by the distill
    // job, so no dataset is read per call).
    absl::StatusOr<JobRecord> full = jobs_->Get(job->id, /*full=*/true);
    if (!full.ok()) return ToGrpcStatus(full.status());
    const auto& stds = full->result.distill().feature_std();
    const std::vector<double> feature_std(stds.begin(), stds.end());
    absl::StatusOr<explain::Counterfactuals> c =
        explain::FindCounterfactuals(**policy, obs, feature_std);
    if (!c.ok()) return ToGrpcStatus(jobs::Prefixed("observation", c.status()));
    AddCounterfactuals(*c, response->mutable_explanation());
  }
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::QueryRegions(grpc::ServerContext* context,
                                               const xrl::v1::QueryRegionsRequest* request,
                                               xrl::v1::QueryRegionsResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = SucceededJob(request->id(), {"distill"});
  if (!job.ok()) return ToGrpcStatus(job.status());
  const xrl::v1::DistillSpec& spec = job->spec.distill();
  if (spec.student() != xrl::v1::STUDENT_TREE) {
    return ToGrpcStatus(absl::FailedPreconditionError(
        absl::StrCat("id: job ", request->id(), " distilled a ", StudentName(spec.student()),
                     " student; regions are a tree's leaves")));
  }
  if (jobs::IsContinuousEnv(spec.env_id())) {
    return ToGrpcStatus(absl::FailedPreconditionError(
        absl::StrCat("id: job ", request->id(), " distilled a regression tree (", spec.env_id(),
                     " has continuous actions); regions are a classification tree's leaves")));
  }
  absl::StatusOr<explain::Box> box = explain::ParseRegionQuery(spec.env_id(), request->where());
  if (!box.ok()) return ToGrpcStatus(jobs::Prefixed("where", box.status()));
  absl::StatusOr<nlohmann::json> artifact = artifacts_->Read(request->id());
  if (!artifact.ok()) return ToGrpcStatus(artifact.status());
  absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(*artifact);
  if (!tree.ok()) {
    return ToGrpcStatus(absl::DataLossError(absl::StrCat(
        "artifact of job ", request->id(), " is not a valid tree: ", tree.status().message())));
  }
  // The teacher's visited states: the dataset the tree was distilled from.
  absl::StatusOr<data::Dataset> dataset = jobs::LoadDataset(*artifacts_, spec.dataset());
  if (!dataset.ok()) return ToGrpcStatus(dataset.status());
  absl::StatusOr<std::vector<explain::Region>> regions =
      explain::QueryRegions(*tree, *box, &*dataset);
  if (!regions.ok()) return ToGrpcStatus(jobs::Prefixed("where", regions.status()));
  for (double v : box->lower) response->add_query_lower(v);
  for (double v : box->upper) response->add_query_upper(v);
  for (const explain::Region& r : *regions) *response->add_regions() = ToProto(r);
  if (request->has_action()) {
    absl::StatusOr<std::optional<std::vector<float>>> witness =
        explain::FindActionWitness(*tree, *box, request->action());
    if (!witness.ok()) return ToGrpcStatus(jobs::Prefixed("action", witness.status()));
    response->set_chooses_action(witness->has_value());
    if (witness->has_value()) {
      for (float v : **witness) response->add_witness(v);
    }
  }
  return grpc::Status::OK;
}

grpc::Status ArtifactServiceImpl::DownloadArtifact(
    grpc::ServerContext* context, const xrl::v1::DownloadArtifactRequest* request,
    grpc::ServerWriter<xrl::v1::ArtifactChunk>* writer) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<JobRecord> job = jobs_->Get(request->id(), /*full=*/false);
  if (!job.ok()) return ToGrpcStatus(job.status());
  absl::StatusOr<int64_t> total = artifacts_->Size(request->id());
  if (total.status().code() == absl::StatusCode::kNotFound) {
    return ToGrpcStatus(
        absl::NotFoundError(absl::StrCat("id: job ", request->id(), " (", job->kind, ", ",
                                         JobStateName(job->state), ") has no artifact")));
  }
  if (!total.ok()) return ToGrpcStatus(total.status());
  // Streamed in chunks: the server never holds a whole artifact for a download.
  constexpr int64_t kChunk = 1 << 20;
  int64_t sent = 0;
  do {
    if (context->IsCancelled()) break;
    absl::StatusOr<std::string> data = artifacts_->ReadRange(request->id(), sent, kChunk);
    if (!data.ok()) return ToGrpcStatus(data.status());
    if (data->empty() && sent > 0) break;
    xrl::v1::ArtifactChunk chunk;
    if (sent == 0) chunk.set_total_size(*total);
    sent += static_cast<int64_t>(data->size());
    const bool last = data->empty();
    *chunk.mutable_data() = *std::move(data);
    if (!writer->Write(chunk) || last) break;
  } while (sent < *total);
  return grpc::Status::OK;
}

}  // namespace xrl::server
