#include "server/upload_job.h"

#include <memory>
#include <type_traits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/data/dataset_io.h"
#include "core/envs/registry.h"
#include "core/export/onnx_continuous_policy.h"
#include "core/export/onnx_policy.h"
#include "server/jobs/common.h"

namespace xrl::server {
namespace {

exports::VecNormalize FromProto(const v1::VecNormalizeStats& in) {
  exports::VecNormalize n;
  n.mean.assign(in.mean().begin(), in.mean().end());
  n.var.assign(in.var().begin(), in.var().end());
  if (in.has_clip_obs()) n.clip_obs = in.clip_obs();
  if (in.has_epsilon()) n.epsilon = in.epsilon();
  return n;
}

// The upload job of a parsed dataset (discrete or continuous actions: the shape is the same; a
// discrete one also counts its classes).
template <typename Dataset>
absl::StatusOr<UploadJob> DatasetJob(const std::string& env_id, int64_t bytes,
                                     absl::StatusOr<Dataset> parsed,
                                     const AdmissionLimits& limits) {
  if (!parsed.ok()) return parsed.status();
  if (absl::Status s = AdmitUploadRows("data", parsed->size(), limits); !s.ok()) return s;
  UploadJob job;
  job.spec.mutable_upload()->set_env_id(env_id);
  job.spec.mutable_upload()->set_bytes(bytes);
  auto d = std::make_shared<const Dataset>(*std::move(parsed));
  job.output = [d](const std::string& id) -> absl::StatusOr<JobOutput> {
    JobOutput out;
    v1::DatasetResult* r = out.result.mutable_upload();
    r->set_dataset(id);
    r->set_rows(d->size());
    r->set_episodes(d->episode_ids.empty() ? 0 : d->episode_ids.back() + 1);
    if constexpr (std::is_same_v<Dataset, data::Dataset>) {
      out.artifact = data::DatasetToJson(*d).dump();
      for (int64_t n : d->ClassCounts()) r->add_class_counts(n);
    } else {
      out.artifact = data::DatasetToJson(*d).dump();
    }
    return out;
  };
  return job;
}

}  // namespace

absl::Status CheckUploadEnvId(const std::string& env_id) {
  if (env_id.empty()) return absl::InvalidArgumentError("env_id: required");
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(env_id);
  if (!env.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("env_id: ", env.status().message()));
  }
  return absl::OkStatus();
}

absl::StatusOr<UploadJob> DatasetUploadJob(const std::string& env_id, const std::string& csv,
                                           const AdmissionLimits& limits) {
  const auto bytes = static_cast<int64_t>(csv.size());
  if (jobs::IsContinuousEnv(env_id)) {
    return DatasetJob(env_id, bytes, data::ParseCsv<rl::Box>(csv, env_id), limits);
  }
  return DatasetJob(env_id, bytes, data::ParseCsv(csv, env_id), limits);
}

namespace {

// The import job of `bytes` as the teacher `Policy` (OnnxPolicy for a discrete action space,
// OnnxContinuousPolicy for a Box): the same spec, saved form and result but for the action
// count or width.
template <typename Policy>
absl::StatusOr<UploadJob> ImportAs(const v1::ImportTeacherChunk& first, const std::string& bytes,
                                   const envs::EnvSpec& env, exports::OnnxPolicyOptions options) {
  absl::StatusOr<Policy> policy = Policy::FromBytes(bytes, env, std::move(options));
  if (!policy.ok()) return policy.status();
  UploadJob job;
  v1::TeacherImportSpec* s = job.spec.mutable_teacher_import();
  s->set_env_id(first.env_id());
  s->set_bytes(static_cast<int64_t>(bytes.size()));
  s->set_output(policy->output());
  s->set_output_kind(exports::OnnxOutputKindName(policy->output_kind()));
  s->set_obs_norm(policy->obs_norm().has_value());
  auto p = std::make_shared<const Policy>(*std::move(policy));
  job.output = [p, env_id = first.env_id()](const std::string& id) -> absl::StatusOr<JobOutput> {
    JobOutput out;
    out.artifact = p->ToJson().dump();
    v1::TeacherImportResult* r = out.result.mutable_teacher_import();
    r->set_teacher(id);
    r->set_env_id(env_id);
    if constexpr (std::is_same_v<Policy, exports::OnnxPolicy>) {
      r->set_num_actions(p->num_actions());
    } else {
      r->set_action_dim(p->action_dim());
    }
    return out;
  };
  return job;
}

}  // namespace

absl::StatusOr<UploadJob> TeacherImportJob(const v1::ImportTeacherChunk& first,
                                           const std::string& bytes) {
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(first.env_id());
  if (!env.ok()) return env.status();
  exports::OnnxPolicyOptions options;
  options.output = first.output();
  absl::StatusOr<exports::OnnxOutputKind> kind =
      exports::ParseOnnxOutputKind(first.output_kind().empty() ? "auto" : first.output_kind());
  if (!kind.ok()) return kind.status();
  options.output_kind = *kind;
  if (first.has_obs_norm()) options.obs_norm = FromProto(first.obs_norm());
  if ((*env)->continuous_actions()) {
    return ImportAs<exports::OnnxContinuousPolicy>(first, bytes, **env, std::move(options));
  }
  return ImportAs<exports::OnnxPolicy>(first, bytes, **env, std::move(options));
}

}  // namespace xrl::server
