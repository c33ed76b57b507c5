#include "core/rl/gaussian_ppo_config.h"

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::rl {
namespace {

constexpr const char* kOwnKeys[] = {"log_std_init", "use_sde", "sde_sample_freq", "ortho_init"};

}  // namespace

absl::Status GaussianPpoConfig::Validate() const {
  if (absl::Status s = ppo.Validate(); !s.ok()) return s;
  if (!(*envs::FindEnv(ppo.env_id))->continuous_actions()) {  // found: ppo.Validate checked it
    return absl::InvalidArgumentError(absl::StrCat(
        "env_id: ", ppo.env_id, " has discrete actions: train it with TrainPpo (PpoConfig)"));
  }
  if (!(log_std_init >= -20.0 && log_std_init <= 2.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("log_std_init = ", log_std_init, " is out of range: allowed [-20, 2]"));
  }
  if (!(sde_sample_freq == -1 || (sde_sample_freq >= 1 && sde_sample_freq <= 1000000))) {
    return absl::InvalidArgumentError(absl::StrCat("sde_sample_freq = ", sde_sample_freq,
                                                   " is out of range: allowed -1 or 1..1000000"));
  }
  return absl::OkStatus();
}

absl::StatusOr<GaussianPpoConfig> GaussianPpoZooPreset(const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if (!(*spec)->continuous_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " has discrete actions: its presets are PpoZooPreset/PpoPreset"));
  }
  GaussianPpoConfig c;
  c.ppo = Sb3PpoDefaults(env_id);
  PpoConfig& p = c.ppo;
  c.use_sde = true;
  if (env_id == "Pendulum-v1") {
    p.num_envs = 4;
    p.total_timesteps = 100000;
    p.n_steps = 1024;
    p.gamma = 0.9;
    p.gae_lambda = 0.95;
    p.learning_rate = 1e-3;
    c.sde_sample_freq = 4;
  } else {  // MountainCarContinuous-v0
    p.normalize_obs = true;
    p.normalize_reward = true;
    p.num_envs = 1;
    p.total_timesteps = 20000;
    p.n_steps = 8;
    p.batch_size = 8;  // the Zoo's 256 exceeds the rollout; SB3 then uses the whole rollout
    p.gamma = 0.9999;
    p.gae_lambda = 0.9;
    p.learning_rate = 7.77e-5;
    p.ent_coef = 0.00429;
    p.clip_range = 0.1;
    p.max_grad_norm = 5.0;
    p.vf_coef = 0.19;
    c.log_std_init = -3.29;
    c.ortho_init = false;
  }
  return c;
}

absl::StatusOr<GaussianPpoConfig> GaussianPpoPreset(const std::string& env_id) {
  if (!envs::EnvRegistry::IsBuiltin(env_id)) {
    // A run-time environment: its named built-in preset, else SB3's defaults with gSDE off.
    absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
    if (!spec.ok()) return spec.status();
    if (!(*spec)->continuous_actions()) {
      return absl::InvalidArgumentError(
          absl::StrCat(env_id, " has discrete actions: its presets are PpoZooPreset/PpoPreset"));
    }
    if ((*spec)->ppo_preset.empty()) {
      GaussianPpoConfig c;
      c.ppo = Sb3PpoDefaults(env_id);
      return c;
    }
    absl::StatusOr<GaussianPpoConfig> c = GaussianPpoPreset((*spec)->ppo_preset);
    if (c.ok()) c->ppo.env_id = env_id;
    return c;
  }
  absl::StatusOr<GaussianPpoConfig> c = GaussianPpoZooPreset(env_id);
  if (!c.ok()) return c;
  if (env_id == "MountainCarContinuous-v0") {
    // Checkpoint selection (see the header): the Zoo's run is unstable.
    c->ppo.eval_interval = 1000;
    c->ppo.eval_episodes = 50;
  }
  return c;
}

nlohmann::json ToJson(const GaussianPpoConfig& c) {
  nlohmann::json j = ToJson(c.ppo);
  j["log_std_init"] = c.log_std_init;
  j["use_sde"] = c.use_sde;
  j["sde_sample_freq"] = c.sde_sample_freq;
  j["ortho_init"] = c.ortho_init;
  return j;
}

absl::Status ApplyJson(const nlohmann::json& j, GaussianPpoConfig* config) {
  if (!j.is_object()) return absl::InvalidArgumentError("config must be a JSON object");
  GaussianPpoConfig c = *config;
  nlohmann::json shared = j;
  nlohmann::json own = nlohmann::json::object();
  for (const char* key : kOwnKeys) {
    if (shared.contains(key)) {
      own[key] = shared[key];
      shared.erase(key);
    }
  }
  util::JsonReader r(own);
  r.ReadOptional("log_std_init", &c.log_std_init);
  r.ReadOptional("use_sde", &c.use_sde);
  r.ReadOptional("sde_sample_freq", &c.sde_sample_freq);
  r.ReadOptional("ortho_init", &c.ortho_init);
  if (!r.ok()) return r.status();
  if (absl::Status s = ApplyJson(shared, &c.ppo); !s.ok()) return s;
  *config = std::move(c);
  return absl::OkStatus();
}

}  // namespace xrl::rl
