#include "server/admission.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/ppo_config.h"

namespace xrl::server {
namespace {

// RESOURCE_EXHAUSTED unless estimate <= limit.
absl::Status Within(const std::string& field, int64_t estimate, const std::string& what,
                    int64_t limit, const char* flag) {
  if (estimate <= limit) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(field, ": ", estimate, " ", what,
                                                   " exceed this server's limit of ", limit,
                                                   " (xrld ", flag, ")"));
}

// The environment's time limit; 0 for an unknown one (validation has named it already).
int64_t EpisodeSteps(const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  return spec.ok() ? (*spec)->max_episode_steps : 0;
}

// Steps of `episodes` whole episodes at worst (each to the time limit), saturating.
int64_t EpisodeBudget(int64_t episodes, const std::string& env_id) {
  return episodes * EpisodeSteps(env_id);
}

// Parameters of an MLP from `in` inputs through `hidden` to `out` outputs (weights and biases).
int64_t MlpParams(int64_t in, const google::protobuf::RepeatedField<int32_t>& hidden, int64_t out) {
  int64_t params = 0;
  for (const int32_t width : hidden) {
    params += in * width + width;
    in = width;
  }
  return params + in * out + out;
}

// Characters a JSON number takes at most with its separating comma, in the shortest round-trip
// form nlohmann writes: a float32 widened to double ("-1.1754942106924411e-38,", 24), a double
// ("-2.2250738585072014e-308,", 25), an int (12).
constexpr int64_t kJsonFloatChars = 24;
constexpr int64_t kJsonDoubleChars = 25;
constexpr int64_t kJsonIntChars = 12;
// Keys, the header and a PPO config's text: well under this.
constexpr int64_t kJsonOverheadBytes = 64 << 10;

}  // namespace

int64_t DatasetArtifactBound(int64_t rows, const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(env_id);
  if (!env.ok()) return 0;
  // A row: its float32 observation and episode id; a discrete teacher's action, probabilities
  // and value, or a continuous one's float32 action vector and value.
  const envs::EnvSpec& e = **env;
  const int64_t per_row =
      e.obs_dim() * kJsonFloatChars + kJsonIntChars + kJsonDoubleChars +
      (e.continuous_actions() ? e.action_dim() * kJsonFloatChars
                              : kJsonIntChars + e.num_actions() * kJsonDoubleChars);
  return rows * per_row + kJsonOverheadBytes;
}

int64_t TeacherArtifactBound(const v1::TrainSpec& t) {
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(t.env_id());
  if (!env.ok()) return 0;
  const envs::EnvSpec& e = **env;
  const int64_t actor_out = e.continuous_actions() ? e.action_dim() : e.num_actions();
  // Both networks' weights and biases, a Gaussian's log-std, the observation normaliser's mean,
  // variance and count.
  const int64_t numbers = MlpParams(e.obs_dim(), t.config().hidden(), actor_out) +
                          MlpParams(e.obs_dim(), t.config().hidden(), 1) + actor_out +
                          2 * e.obs_dim() + 1;
  return numbers * kJsonDoubleChars + kJsonOverheadBytes;
}

TrainCost EstimateTrainCost(const v1::TrainSpec& t) {
  const v1::PpoOverrides& c = t.config();
  absl::StatusOr<const envs::EnvSpec*> env = envs::FindEnv(t.env_id());
  const int64_t obs_dim = env.ok() ? (*env)->obs_dim() : 1;
  const bool continuous = env.ok() && (*env)->continuous_actions();
  const int64_t action_dim = !env.ok() ? 1 : (continuous ? (*env)->action_dim() : 1);
  const int64_t actor_out = !env.ok() ? 1 : (continuous ? action_dim : (*env)->num_actions());
  const int64_t params =
      MlpParams(obs_dim, c.hidden(), actor_out) + MlpParams(obs_dim, c.hidden(), 1) + action_dim;
  int64_t widths = 0;  // activations of one sample through one network
  for (const int32_t width : c.hidden()) widths += width;
  widths += actor_out + 1;
  const int64_t rows = int64_t{c.num_envs()} * c.n_steps();
  TrainCost cost;
  // Per rollout row: the float32 observation and action, the log-probability (4), value, reward
  // and bootstrap value (8 each), two flags, GAE's advantage and return (8 each), the shuffle
  // index (4), rounded up to 64 bytes beside the observation and action.
  cost.memory_bytes = rows * (4 * obs_dim + 4 * action_dim + 64);
  // A minibatch through both networks: inputs, pre-activations, activations and their gradients.
  cost.memory_bytes += int64_t{c.batch_size()} * (obs_dim + 4 * widths) * 4 * 2;
  // A rollout step's forward pass over num_envs observations, both networks.
  cost.memory_bytes += int64_t{c.num_envs()} * widths * 4 * 2 * 2;
  // Weights, gradients, two Adam moments, the best snapshot and a checkpoint's copy: float32.
  cost.memory_bytes += params * 4 * 6;
  // Each collected step runs both networks forward (2 operations per parameter); each epoch runs
  // every row forward and backward (6). Training runs whole rollouts.
  const int64_t steps = rows > 0 ? (t.timesteps() + rows - 1) / rows * rows : 0;
  const double flops = static_cast<double>(steps) * static_cast<double>(params) *
                       (2.0 + 6.0 * static_cast<double>(c.n_epochs()));
  cost.flops = flops >= 9e18 ? int64_t{9'000'000'000'000'000'000} : static_cast<int64_t>(flops);
  return cost;
}

namespace {

absl::Status AdmitTrain(const v1::TrainSpec& t, const AdmissionLimits& limits) {
  const v1::PpoOverrides& c = t.config();
  const int64_t rollout = int64_t{c.num_envs()} * c.n_steps();
  if (t.timesteps() < rollout) {
    return absl::InvalidArgumentError(absl::StrCat(
        "train.timesteps: ", t.timesteps(), " is less than one rollout (config.num_envs ",
        c.num_envs(), " x config.n_steps ", c.n_steps(), " = ", rollout,
        " steps), the least PPO trains; ask for at least ", rollout));
  }
  if (absl::Status s = Within("train.timesteps", t.timesteps(), "environment steps",
                              limits.max_job_steps, "--max-job-steps");
      !s.ok()) {
    return s;
  }
  const TrainCost cost = EstimateTrainCost(t);
  if (absl::Status s =
          Within("train.config (num_envs x n_steps, batch_size, hidden)", cost.memory_bytes,
                 "bytes of training memory (rollout, minibatch, "
                 "networks)",
                 limits.max_rollout_bytes, "--max-rollout-bytes");
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          Within("train (timesteps x n_epochs x the networks' size)", cost.flops,
                 "floating-point operations", limits.max_train_flops, "--max-train-flops");
      !s.ok()) {
    return s;
  }
  return Within("train.config.hidden", TeacherArtifactBound(t), "bytes of saved teacher at most",
                limits.max_artifact_bytes, "--max-artifact-bytes");
}

// The dataset artifact of `rows` rows on env_id against --max-artifact-bytes.
absl::Status AdmitDatasetArtifact(const std::string& field, int64_t rows, const std::string& env_id,
                                  const AdmissionLimits& limits) {
  return Within(field, DatasetArtifactBound(rows, env_id),
                absl::StrCat("bytes of dataset artifact at most (", rows, " rows of ", env_id, ")"),
                limits.max_artifact_bytes, "--max-artifact-bytes");
}

absl::Status AdmitDagger(const std::string& field, const v1::DaggerOptions& d,
                         const std::string& env_id, const AdmissionLimits& limits) {
  const int64_t rows = int64_t{d.iterations()} * d.steps_per_iteration();
  if (absl::Status s =
          Within(field + ".iterations x " + field + ".steps_per_iteration", rows,
                 "aggregated dataset rows", limits.max_dataset_rows, "--max-dataset-rows");
      !s.ok()) {
    return s;
  }
  const int64_t steps = rows + int64_t{d.iterations()} * EpisodeBudget(d.eval_episodes(), env_id);
  return Within(field, steps, "environment steps (rollouts and evaluation episodes)",
                limits.max_job_steps, "--max-job-steps");
}

}  // namespace

absl::Status AdmissionLimits::Validate() const {
  if (max_job_steps < 1) return absl::InvalidArgumentError("--max-job-steps must be >= 1");
  if (max_dataset_rows < 1) return absl::InvalidArgumentError("--max-dataset-rows must be >= 1");
  if (max_rollout_bytes < 1) return absl::InvalidArgumentError("--max-rollout-bytes must be >= 1");
  if (max_train_flops < 1) return absl::InvalidArgumentError("--max-train-flops must be >= 1");
  if (max_upload_bytes < 1) return absl::InvalidArgumentError("--max-upload-bytes must be >= 1");
  if (max_artifact_bytes < 1) {
    return absl::InvalidArgumentError("--max-artifact-bytes must be >= 1");
  }
  return absl::OkStatus();
}

absl::Status AdmitUploadBytes(const std::string& field, int64_t received,
                              const AdmissionLimits& limits) {
  if (received <= limits.max_upload_bytes) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrCat(field, ": the upload passed this server's limit of ", limits.max_upload_bytes,
                   " bytes (xrld --max-upload-bytes); refused at ", received, " bytes"));
}

absl::Status AdmitUploadRows(const std::string& field, int64_t rows,
                             const AdmissionLimits& limits) {
  if (rows <= limits.max_dataset_rows) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrCat(field, ": the upload passed this server's limit of ", limits.max_dataset_rows,
                   " dataset rows (xrld --max-dataset-rows); refused at row ", rows));
}

absl::Status AdmitArtifactBytes(int64_t bytes, const AdmissionLimits& limits) {
  return Within("artifact", bytes, "bytes", limits.max_artifact_bytes, "--max-artifact-bytes");
}

absl::Status Admit(const v1::JobSpec& spec, const AdmissionLimits& limits) {
  switch (spec.kind_case()) {
    case v1::JobSpec::kTrain:
      return AdmitTrain(spec.train(), limits);
    case v1::JobSpec::kCollect: {
      const int64_t steps = spec.collect().steps();
      if (absl::Status s = Within("collect.steps", steps, "dataset rows", limits.max_dataset_rows,
                                  "--max-dataset-rows");
          !s.ok()) {
        return s;
      }
      if (absl::Status s = Within("collect.steps", steps, "environment steps", limits.max_job_steps,
                                  "--max-job-steps");
          !s.ok()) {
        return s;
      }
      return AdmitDatasetArtifact("collect.steps", steps, spec.collect().env_id(), limits);
    }
    case v1::JobSpec::kDistill: {
      const v1::DistillSpec& d = spec.distill();
      if (d.method() == v1::METHOD_DAGGER || d.method() == v1::METHOD_VIPER) {
        return AdmitDagger("distill.dagger", d.dagger(), d.env_id(), limits);
      }
      return absl::OkStatus();
    }
    case v1::JobSpec::kEvaluate: {
      const v1::EvaluateSpec& e = spec.evaluate();
      return Within("evaluate.episodes", EpisodeBudget(e.episodes(), e.env_id()),
                    absl::StrCat("environment steps at most (", e.episodes(), " episodes of up to ",
                                 EpisodeSteps(e.env_id()), ")"),
                    limits.max_job_steps, "--max-job-steps");
    }
    case v1::JobSpec::kPipeline: {
      const v1::PipelineSpec& p = spec.pipeline();
      if (absl::Status s = Within("pipeline.steps", p.steps(), "dataset rows",
                                  limits.max_dataset_rows, "--max-dataset-rows");
          !s.ok()) {
        return s;
      }
      for (const std::string& env : p.env_ids()) {
        absl::StatusOr<rl::PpoConfig> preset = rl::PpoPreset(env);
        const int64_t timesteps =
            p.has_timesteps() ? p.timesteps() : (preset.ok() ? preset->total_timesteps : 0);
        if (absl::Status s = Within("pipeline.timesteps", timesteps,
                                    absl::StrCat("environment steps of training on ", env),
                                    limits.max_job_steps, "--max-job-steps");
            !s.ok()) {
          return s;
        }
        if (absl::Status s =
                Within("pipeline.episodes", EpisodeBudget(p.episodes(), env),
                       absl::StrCat("environment steps at most per evaluation on ", env, " (",
                                    p.episodes(), " episodes of up to ", EpisodeSteps(env), ")"),
                       limits.max_job_steps, "--max-job-steps");
            !s.ok()) {
          return s;
        }
        if (absl::Status s = AdmitDatasetArtifact("pipeline.steps", p.steps(), env, limits);
            !s.ok()) {
          return s;
        }
      }
      return absl::OkStatus();
    }
    default:
      return absl::OkStatus();
  }
}

}  // namespace xrl::server
