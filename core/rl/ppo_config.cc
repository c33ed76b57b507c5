#include "core/rl/ppo_config.h"

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::rl {
namespace {

absl::Status OutOfRange(const char* field, const std::string& value, const char* range) {
  return absl::InvalidArgumentError(
      absl::StrCat(field, " = ", value, " is out of range: allowed ", range));
}

#define XRL_CHECK_RANGE(field, cond, range) \
  if (!(cond)) return OutOfRange(#field, absl::StrCat(field), range)

}  // namespace

absl::Status PpoConfig::Validate() const {
  if (absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id); !spec.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("env_id: ", spec.status().message()));
  }
  XRL_CHECK_RANGE(total_timesteps, total_timesteps >= 1 && total_timesteps <= 1000000000,
                  "1..1000000000");
  XRL_CHECK_RANGE(num_envs, num_envs >= 1 && num_envs <= 1024, "1..1024");
  XRL_CHECK_RANGE(n_steps, n_steps >= 1 && n_steps <= 100000, "1..100000");
  XRL_CHECK_RANGE(batch_size, batch_size >= 1 && batch_size <= num_envs * n_steps,
                  "1..num_envs*n_steps");
  XRL_CHECK_RANGE(n_epochs, n_epochs >= 1 && n_epochs <= 1000, "1..1000");
  XRL_CHECK_RANGE(gamma, gamma > 0.0 && gamma <= 1.0, "(0, 1]");
  XRL_CHECK_RANGE(gae_lambda, gae_lambda >= 0.0 && gae_lambda <= 1.0, "[0, 1]");
  XRL_CHECK_RANGE(learning_rate, learning_rate > 0.0 && learning_rate <= 1.0, "(0, 1]");
  XRL_CHECK_RANGE(clip_range, clip_range > 0.0 && clip_range <= 1.0, "(0, 1]");
  XRL_CHECK_RANGE(ent_coef, ent_coef >= 0.0 && ent_coef <= 1.0, "[0, 1]");
  XRL_CHECK_RANGE(vf_coef, vf_coef > 0.0 && vf_coef <= 100.0, "(0, 100]");
  XRL_CHECK_RANGE(max_grad_norm, max_grad_norm > 0.0 && max_grad_norm <= 1e6, "(0, 1e6]");
  XRL_CHECK_RANGE(clip_obs, clip_obs > 0.0, "> 0");
  XRL_CHECK_RANGE(clip_reward, clip_reward > 0.0, "> 0");
  XRL_CHECK_RANGE(adam_epsilon, adam_epsilon > 0.0 && adam_epsilon <= 1.0, "(0, 1]");
  XRL_CHECK_RANGE(eval_interval, eval_interval >= 0 && eval_interval <= 1000000000,
                  "0..1000000000");
  XRL_CHECK_RANGE(threads, threads == 1 || threads == 2, "1 or 2");
  XRL_CHECK_RANGE(eval_episodes, eval_episodes >= 1 && eval_episodes <= 1000, "1..1000");
  if (hidden.empty() || hidden.size() > 4) {
    return OutOfRange("hidden (number of layers)", absl::StrCat(hidden.size()), "1..4");
  }
  for (int h : hidden) {
    if (h < 1 || h > 1024) return OutOfRange("hidden (layer width)", absl::StrCat(h), "1..1024");
  }
  if (activation != "tanh" && activation != "relu") {
    return absl::InvalidArgumentError(
        absl::StrCat("activation = '", activation, "' is not one of: tanh, relu"));
  }
  return absl::OkStatus();
}

PpoConfig Sb3PpoDefaults(const std::string& env_id) {
  PpoConfig c;
  c.env_id = env_id;
  c.batch_size = 64;
  c.n_epochs = 10;
  c.gamma = 0.99;
  c.gae_lambda = 0.95;
  c.learning_rate = 3e-4;
  c.linear_lr = false;
  c.clip_range = 0.2;
  c.linear_clip = false;
  c.ent_coef = 0.0;
  c.vf_coef = 0.5;
  c.max_grad_norm = 0.5;
  return c;
}

absl::StatusOr<PpoConfig> PpoZooPreset(const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  if ((*spec)->continuous_actions()) {
    return absl::InvalidArgumentError(absl::StrCat(
        env_id, " has continuous actions: its presets are GaussianPpoZooPreset/GaussianPpoPreset"));
  }
  if (env_id != "MountainCar-v0" && env_id != "Acrobot-v1") {
    PpoConfig c;  // the defaults are CartPole-v1's preset
    c.env_id = env_id;
    return c;
  }
  PpoConfig c = Sb3PpoDefaults(env_id);
  c.total_timesteps = 1000000;
  c.num_envs = 16;
  c.n_epochs = 4;
  c.normalize_obs = true;
  c.normalize_reward = true;
  c.n_steps = env_id == "MountainCar-v0" ? 16 : 256;
  c.gae_lambda = env_id == "MountainCar-v0" ? 0.98 : 0.94;
  return c;
}

absl::StatusOr<PpoConfig> PpoPreset(const std::string& env_id) {
  if (!envs::EnvRegistry::IsBuiltin(env_id)) {
    // A run-time environment: its named built-in preset, else the default (PpoConfig's).
    absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
    if (!spec.ok()) return spec.status();
    if ((*spec)->ppo_preset.empty()) return PpoZooPreset(env_id);
    absl::StatusOr<PpoConfig> c = PpoPreset((*spec)->ppo_preset);
    if (c.ok()) c->env_id = env_id;
    return c;
  }
  absl::StatusOr<PpoConfig> c = PpoZooPreset(env_id);
  if (!c.ok()) return c;
  if (env_id == "MountainCar-v0" || env_id == "Acrobot-v1") c->n_epochs = 10;
  if (env_id == "MountainCar-v0") {
    c->normalize_reward = false;
    c->eval_interval = 10000;
    c->eval_episodes = 50;
  }
  return c;
}

nlohmann::json ToJson(const PpoConfig& c) {
  return {{"env_id", c.env_id},
          {"total_timesteps", c.total_timesteps},
          {"seed", c.seed},
          {"num_envs", c.num_envs},
          {"n_steps", c.n_steps},
          {"batch_size", c.batch_size},
          {"n_epochs", c.n_epochs},
          {"gamma", c.gamma},
          {"gae_lambda", c.gae_lambda},
          {"learning_rate", c.learning_rate},
          {"linear_lr", c.linear_lr},
          {"clip_range", c.clip_range},
          {"linear_clip", c.linear_clip},
          {"ent_coef", c.ent_coef},
          {"vf_coef", c.vf_coef},
          {"max_grad_norm", c.max_grad_norm},
          {"normalize_advantage", c.normalize_advantage},
          {"normalize_obs", c.normalize_obs},
          {"normalize_reward", c.normalize_reward},
          {"clip_obs", c.clip_obs},
          {"clip_reward", c.clip_reward},
          {"hidden", c.hidden},
          {"activation", c.activation},
          {"adam_epsilon", c.adam_epsilon},
          {"eval_interval", c.eval_interval},
          {"eval_episodes", c.eval_episodes},
          {"eval_seed", c.eval_seed},
          {"threads", c.threads}};
}

absl::Status ApplyJson(const nlohmann::json& j, PpoConfig* config) {
  PpoConfig c = *config;
  util::JsonReader r(j);
  r.ReadOptional("env_id", &c.env_id);
  r.ReadOptional("total_timesteps", &c.total_timesteps);
  r.ReadOptional("seed", &c.seed);
  r.ReadOptional("num_envs", &c.num_envs);
  r.ReadOptional("n_steps", &c.n_steps);
  r.ReadOptional("batch_size", &c.batch_size);
  r.ReadOptional("n_epochs", &c.n_epochs);
  r.ReadOptional("gamma", &c.gamma);
  r.ReadOptional("gae_lambda", &c.gae_lambda);
  r.ReadOptional("learning_rate", &c.learning_rate);
  r.ReadOptional("linear_lr", &c.linear_lr);
  r.ReadOptional("clip_range", &c.clip_range);
  r.ReadOptional("linear_clip", &c.linear_clip);
  r.ReadOptional("ent_coef", &c.ent_coef);
  r.ReadOptional("vf_coef", &c.vf_coef);
  r.ReadOptional("max_grad_norm", &c.max_grad_norm);
  r.ReadOptional("normalize_advantage", &c.normalize_advantage);
  r.ReadOptional("normalize_obs", &c.normalize_obs);
  r.ReadOptional("normalize_reward", &c.normalize_reward);
  r.ReadOptional("clip_obs", &c.clip_obs);
  r.ReadOptional("clip_reward", &c.clip_reward);
  r.ReadOptional("hidden", &c.hidden);
  r.ReadOptional("activation", &c.activation);
  r.ReadOptional("adam_epsilon", &c.adam_epsilon);
  r.ReadOptional("eval_interval", &c.eval_interval);
  r.ReadOptional("eval_episodes", &c.eval_episodes);
  r.ReadOptional("eval_seed", &c.eval_seed);
  r.ReadOptional("threads", &c.threads);
  r.RejectUnknownKeys();
  if (r.ok()) *config = std::move(c);
  return r.status();
}

}  // namespace xrl::rl
