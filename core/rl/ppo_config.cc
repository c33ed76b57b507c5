#include "core/rl/ppo_config.h"

#include <limits>
#include <type_traits>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"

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

absl::StatusOr<PpoConfig> PpoZooPreset(const std::string& env_id) {
  if (absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id); !spec.ok()) {
    return spec.status();
  }
  PpoConfig c;  // the defaults are CartPole-v1's preset
  c.env_id = env_id;
  if (env_id == "MountainCar-v0" || env_id == "Acrobot-v1") {
    c.total_timesteps = 1000000;
    c.num_envs = 16;
    c.batch_size = 64;
    c.n_epochs = 4;
    c.gamma = 0.99;
    c.learning_rate = 3e-4;
    c.linear_lr = false;
    c.clip_range = 0.2;
    c.linear_clip = false;
    c.normalize_obs = true;
    c.normalize_reward = true;
    c.n_steps = env_id == "MountainCar-v0" ? 16 : 256;
    c.gae_lambda = env_id == "MountainCar-v0" ? 0.98 : 0.94;
  }
  return c;
}

absl::StatusOr<PpoConfig> PpoPreset(const std::string& env_id) {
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

namespace {

template <typename T>
absl::Status Read(const nlohmann::json& value, const std::string& key, T* out) {
  bool ok = true;
  if constexpr (std::is_same_v<T, bool>) {
    ok = value.is_boolean();
  } else if constexpr (std::is_integral_v<T>) {
    if (value.is_number_unsigned()) {
      ok = value.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max());
    } else if (value.is_number_integer()) {
      if constexpr (std::is_signed_v<T>) {
        const int64_t v = value.get<int64_t>();
        ok = v >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
             v <= static_cast<int64_t>(std::numeric_limits<T>::max());
      } else {
        ok = false;
      }
    } else {
      ok = false;
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    ok = value.is_number();
  }
  if (ok) {
    try {
      *out = value.get<T>();
      return absl::OkStatus();
    } catch (const nlohmann::json::exception&) {
    }
  }
  return absl::InvalidArgumentError(
      absl::StrCat("config field '", key, "' has the wrong type or is out of range"));
}

}  // namespace

absl::Status ApplyJson(const nlohmann::json& j, PpoConfig* c) {
  if (!j.is_object()) return absl::InvalidArgumentError("config must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    absl::Status s;
    if (key == "env_id")
      s = Read(value, key, &c->env_id);
    else if (key == "total_timesteps")
      s = Read(value, key, &c->total_timesteps);
    else if (key == "seed")
      s = Read(value, key, &c->seed);
    else if (key == "num_envs")
      s = Read(value, key, &c->num_envs);
    else if (key == "n_steps")
      s = Read(value, key, &c->n_steps);
    else if (key == "batch_size")
      s = Read(value, key, &c->batch_size);
    else if (key == "n_epochs")
      s = Read(value, key, &c->n_epochs);
    else if (key == "gamma")
      s = Read(value, key, &c->gamma);
    else if (key == "gae_lambda")
      s = Read(value, key, &c->gae_lambda);
    else if (key == "learning_rate")
      s = Read(value, key, &c->learning_rate);
    else if (key == "linear_lr")
      s = Read(value, key, &c->linear_lr);
    else if (key == "clip_range")
      s = Read(value, key, &c->clip_range);
    else if (key == "linear_clip")
      s = Read(value, key, &c->linear_clip);
    else if (key == "ent_coef")
      s = Read(value, key, &c->ent_coef);
    else if (key == "vf_coef")
      s = Read(value, key, &c->vf_coef);
    else if (key == "max_grad_norm")
      s = Read(value, key, &c->max_grad_norm);
    else if (key == "normalize_advantage")
      s = Read(value, key, &c->normalize_advantage);
    else if (key == "normalize_obs")
      s = Read(value, key, &c->normalize_obs);
    else if (key == "normalize_reward")
      s = Read(value, key, &c->normalize_reward);
    else if (key == "clip_obs")
      s = Read(value, key, &c->clip_obs);
    else if (key == "clip_reward")
      s = Read(value, key, &c->clip_reward);
    else if (key == "hidden")
      s = Read(value, key, &c->hidden);
    else if (key == "activation")
      s = Read(value, key, &c->activation);
    else if (key == "adam_epsilon")
      s = Read(value, key, &c->adam_epsilon);
    else if (key == "eval_interval")
      s = Read(value, key, &c->eval_interval);
    else if (key == "eval_episodes")
      s = Read(value, key, &c->eval_episodes);
    else if (key == "eval_seed")
      s = Read(value, key, &c->eval_seed);
    else if (key == "threads")
      s = Read(value, key, &c->threads);
    else
      return absl::InvalidArgumentError(absl::StrCat("unknown config field '", key, "'"));
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace xrl::rl
