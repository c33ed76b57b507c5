// Train jobs: a PPO teacher from the environment's preset with the spec's overrides; a Gaussian
// PPO teacher (GaussianPpoPreset) for a continuous-action environment.
#include <string>
#include <vector>

#include "core/rl/gaussian_ppo_trainer.h"
#include "core/rl/ppo_trainer.h"
#include "server/jobs/common.h"
#include "server/jobs/job_kinds.h"
#include "server/proto_convert.h"

namespace xrl::server::jobs {
namespace {

// A core Validate() error of the train config, naming TrainSpec's own fields or the
// PpoOverrides field.
absl::Status TrainFieldError(const absl::Status& s) {
  return FieldPath("train", s, [](const std::string& field) -> std::string {
    if (field == "total_timesteps") return "timesteps";
    if (field == "seed" || field == "env_id") return field;
    return "config." + field;
  });
}

// The complete configuration a train spec for a discrete-action environment asks for;
// INVALID_ARGUMENT names the field.
absl::StatusOr<rl::PpoConfig> ConfigOf(const v1::TrainSpec& spec) {
  absl::StatusOr<rl::PpoConfig> config = rl::PpoPreset(spec.env_id());
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "train.env_id: ", spec.env_id().empty() ? "required; " : "", config.status().message()));
  }
  if (const std::string field = FirstGaussianOverride(spec.config()); !field.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("train.config.", field,
                                                   ": only for continuous-action environments (",
                                                   spec.env_id(), " has discrete actions)"));
  }
  ApplyOverrides(spec.config(), &*config);
  config->seed = spec.seed();
  if (spec.has_timesteps()) config->total_timesteps = spec.timesteps();
  if (absl::Status s = config->Validate(); !s.ok()) return TrainFieldError(s);
  return config;
}

// The same for a continuous-action environment (Gaussian PPO).
absl::StatusOr<rl::GaussianPpoConfig> GaussianConfigOf(const v1::TrainSpec& spec) {
  absl::StatusOr<rl::GaussianPpoConfig> config = rl::GaussianPpoPreset(spec.env_id());
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("train.env_id: ", config.status().message()));
  }
  ApplyOverrides(spec.config(), &*config);
  config->ppo.seed = spec.seed();
  if (spec.has_timesteps()) config->ppo.total_timesteps = spec.timesteps();
  if (absl::Status s = config->Validate(); !s.ok()) return TrainFieldError(s);
  return config;
}

// Fills the stored spec from the complete configuration.
template <typename Config>
ValidatedSpec Normalised(const rl::PpoConfig& ppo, const Config& config) {
  ValidatedSpec out;
  v1::TrainSpec* train = out.spec.mutable_train();
  train->set_env_id(ppo.env_id);
  train->set_seed(ppo.seed);
  train->set_timesteps(ppo.total_timesteps);
  *train->mutable_config() = ToProto(config);
  return out;
}

absl::StatusOr<ValidatedSpec> Validate(const v1::JobSpec& spec, const JobLookup&) {
  if (IsContinuousEnv(spec.train().env_id())) {
    absl::StatusOr<rl::GaussianPpoConfig> config = GaussianConfigOf(spec.train());
    if (!config.ok()) return config.status();
    return Normalised(config->ppo, *config);
  }
  absl::StatusOr<rl::PpoConfig> config = ConfigOf(spec.train());
  if (!config.ok()) return config.status();
  return Normalised(*config, *config);
}

// The result's figures shared by both trainers.
void FillResult(const JobRecord& job, const std::string& env_id,
                const std::vector<rl::TrainProgress>& curve, int64_t selected_timesteps,
                double wall_seconds, v1::TrainResult* r) {
  r->set_teacher(job.id);
  r->set_env_id(env_id);
  if (!curve.empty()) {
    r->set_timesteps(curve.back().timesteps);
    r->set_mean_return(curve.back().mean_return);
  }
  r->set_selected_timesteps(selected_timesteps);
  r->set_wall_seconds(wall_seconds);
  for (const rl::TrainProgress& p : curve) {
    // Before the first episode ends the mean return is a placeholder 0: no point of the curve.
    if (p.episodes <= 0) continue;
    v1::CurvePoint* point = r->add_curve();
    point->set_timesteps(p.timesteps);
    point->set_mean_return(p.mean_return);
  }
}

absl::StatusOr<JobOutput> Run(const JobRecord& job, JobContext& ctx) {
  const auto on_progress = [&](const rl::TrainProgress& p) {
    v1::JobMetrics metrics;
    *metrics.mutable_train() = ToProto(p);
    ctx.report(static_cast<double>(p.timesteps) / p.total_timesteps, metrics);
  };
  JobOutput out;
  if (IsContinuousEnv(job.spec.train().env_id())) {
    absl::StatusOr<rl::GaussianPpoConfig> config = GaussianConfigOf(job.spec.train());
    if (!config.ok()) return config.status();
    rl::TrainCheckpointing checkpointing = CheckpointingOf(job, ctx, "timesteps");
    absl::StatusOr<rl::GaussianTrainResult> trained =
        rl::TrainGaussianPpo(*config, on_progress, &ctx.cancel, &checkpointing);
    if (!trained.ok()) return trained.status();
    out.artifact = trained->teacher.ToJson().dump();
    FillResult(job, config->ppo.env_id, trained->curve, trained->selected_timesteps,
               trained->wall_seconds, out.result.mutable_train());
    return out;
  }
  absl::StatusOr<rl::PpoConfig> config = ConfigOf(job.spec.train());
  if (!config.ok()) return config.status();
  rl::TrainCheckpointing checkpointing = CheckpointingOf(job, ctx, "timesteps");
  absl::StatusOr<rl::TrainResult> trained =
      rl::TrainPpo(*config, on_progress, &ctx.cancel, &checkpointing);
  if (!trained.ok()) return trained.status();
  out.artifact = trained->teacher.ToJson().dump();
  FillResult(job, config->env_id, trained->curve, trained->selected_timesteps,
             trained->wall_seconds, out.result.mutable_train());
  return out;
}

}  // namespace

JobKind TrainKind() { return {.id = JobKindId::kTrain, .validate = Validate, .run = Run}; }

}  // namespace xrl::server::jobs
