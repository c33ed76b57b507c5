// Train jobs: a PPO teacher from the environment's preset with the spec's overrides.
#include "core/rl/ppo_trainer.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

// The complete configuration a train spec asks for; INVALID_ARGUMENT names the field.
absl::StatusOr<rl::PpoConfig> ConfigOf(const v1::TrainSpec& spec) {
  absl::StatusOr<rl::PpoConfig> config = rl::PpoPreset(spec.env_id());
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "train.env_id: ", spec.env_id().empty() ? "required; " : "", config.status().message()));
  }
  ApplyOverrides(spec.config(), &*config);
  config->seed = spec.seed();
  if (spec.has_timesteps()) config->total_timesteps = spec.timesteps();
  if (absl::Status s = config->Validate(); !s.ok()) {
    // TrainSpec's own fields, else a PpoOverrides field.
    return FieldPath("train", s, [](const std::string& field) -> std::string {
      if (field == "total_timesteps") return "timesteps";
      if (field == "seed" || field == "env_id") return field;
      return "config." + field;
    });
  }
  return config;
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup&) {
  absl::StatusOr<rl::PpoConfig> config = ConfigOf(spec.train());
  if (!config.ok()) return config.status();
  ValidatedSpec out;
  v1::TrainSpec* train = out.spec.mutable_train();
  train->set_env_id(config->env_id);
  train->set_seed(config->seed);
  train->set_timesteps(config->total_timesteps);
  *train->mutable_config() = ToProto(*config);
  return out;
}

absl::StatusOr<JobOutput> Run(const JobRecord& job, JobContext& ctx) {
  absl::StatusOr<rl::PpoConfig> config = ConfigOf(job.spec.train());
  if (!config.ok()) return config.status();
  absl::StatusOr<rl::TrainResult> trained = rl::TrainPpo(
      *config,
      [&](const rl::TrainProgress& p) {
        v1::JobMetrics metrics;
        *metrics.mutable_train() = ToProto(p);
        ctx.report(static_cast<double>(p.timesteps) / p.total_timesteps, metrics);
      },
      &ctx.cancel);
  if (!trained.ok()) return trained.status();
  JobOutput out;
  out.artifact = trained->teacher.ToJson().dump();
  v1::TrainResult* r = out.result.mutable_train();
  r->set_teacher(job.id);
  r->set_env_id(config->env_id);
  if (!trained->curve.empty()) {
    r->set_timesteps(trained->curve.back().timesteps);
    r->set_mean_return(trained->curve.back().mean_return);
  }
  r->set_selected_timesteps(trained->selected_timesteps);
  r->set_wall_seconds(trained->wall_seconds);
  for (const rl::TrainProgress& p : trained->curve) {
    v1::CurvePoint* point = r->add_curve();
    point->set_timesteps(p.timesteps);
    point->set_mean_return(p.mean_return);
  }
  return out;
}

}  // namespace

JobKind TrainKind() { return {.name = "train", .validate = Validate, .run = Run}; }

}  // namespace xrl::server::jobs
