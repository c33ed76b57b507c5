#include "core/rl/gaussian_ppo_teacher.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/gaussian.h"
#include "core/rl/mlp_json.h"
#include "core/util/json_reader.h"

namespace xrl::rl {
namespace {

constexpr char kFormatName[] = "xrl.gaussian_ppo_teacher";

}  // namespace

GaussianPpoTeacher::GaussianPpoTeacher(GaussianPpoConfig config, nn::Mlp actor, nn::Mlp critic,
                                       Eigen::VectorXf log_std,
                                       std::optional<ObservationNormalizer> normalizer)
    : config_(std::move(config)),
      actor_(std::move(actor)),
      critic_(std::move(critic)),
      log_std_(std::move(log_std)),
      normalizer_(std::move(normalizer)) {
  const envs::EnvSpec& spec = **envs::FindEnv(config_.ppo.env_id);  // precondition: valid
  low_ = spec.action_box.low;
  high_ = spec.action_box.high;
}

Eigen::MatrixXf GaussianPpoTeacher::Prepare(std::span<const float> obs) const {
  Eigen::MatrixXf x(obs.size(), 1);
  if (normalizer_.has_value()) {
    normalizer_->Normalize(obs, {x.data(), obs.size()});
  } else {
    for (size_t i = 0; i < obs.size(); ++i) x(i, 0) = obs[i];
  }
  return x;
}

void GaussianPpoTeacher::Mean(std::span<const float> obs, std::span<float> mean) const {
  Eigen::MatrixXf out;
  actor_.Forward(Prepare(obs), &out);
  for (int k = 0; k < action_dim(); ++k) mean[k] = out(k, 0);
}

void GaussianPpoTeacher::Act(std::span<const float> obs, std::span<float> action) const {
  Mean(obs, action);
  for (int k = 0; k < action_dim(); ++k) action[k] = std::clamp(action[k], low_[k], high_[k]);
}

std::vector<float> GaussianPpoTeacher::LogSigma(std::span<const float> obs) const {
  if (!config_.use_sde)
    return std::vector<float>(log_std_.data(), log_std_.data() + log_std_.size());
  Eigen::MatrixXf out;
  nn::MlpCache<float> cache;
  actor_.Forward(Prepare(obs), &out, &cache);
  const Eigen::MatrixXf& latent = cache.inputs.back();
  const Eigen::Map<const Eigen::MatrixXf> log_std(log_std_.data(), latent.rows(), action_dim());
  const Eigen::MatrixXf log_sigma = SdeLogSigma(latent, log_std);
  return std::vector<float>(log_sigma.data(), log_sigma.data() + log_sigma.size());
}

double GaussianPpoTeacher::Value(std::span<const float> obs) const {
  Eigen::MatrixXf v;
  critic_.Forward(Prepare(obs), &v);
  return v(0, 0);
}

bool GaussianPpoTeacher::Equal(const GaussianPpoTeacher& other) const {
  if (!SameMlp(actor_, other.actor_) || !SameMlp(critic_, other.critic_)) return false;
  if (log_std_.size() != other.log_std_.size() ||
      !(log_std_.array() == other.log_std_.array()).all()) {
    return false;
  }
  if (normalizer_.has_value() != other.normalizer_.has_value()) return false;
  if (normalizer_.has_value()) {
    const RunningMeanStd& a = normalizer_->stats();
    const RunningMeanStd& b = other.normalizer_->stats();
    if (a.mean() != b.mean() || a.var() != b.var() || a.count() != b.count()) return false;
  }
  return config_ == other.config_ && reward_scale_ == other.reward_scale_;
}

nlohmann::json GaussianPpoTeacher::ToJson() const {
  nlohmann::json j = {
      {"format", kFormatName},
      {"version", kFormatVersion},
      {"env_id", config_.ppo.env_id},
      {"config", rl::ToJson(config_)},
      {"actor", MlpToJson(actor_)},
      {"critic", MlpToJson(critic_)},
      {"log_std", std::vector<float>(log_std_.data(), log_std_.data() + log_std_.size())}};
  j["obs_normalizer"] = normalizer_.has_value() ? normalizer_->ToJson() : nlohmann::json(nullptr);
  j["reward_scale"] = reward_scale_;
  return j;
}

absl::StatusOr<GaussianPpoTeacher> GaussianPpoTeacher::FromJson(const nlohmann::json& j,
                                                                std::string_view expected_env_id) {
  util::JsonReader r(j);
  r.ReadHeader(kFormatName, kFormatVersion, "Gaussian PPO teacher");
  std::string env_id;
  r.Read("env_id", &env_id);
  GaussianPpoConfig config;
  if (const nlohmann::json* c = r.Find("config"); c != nullptr) {
    r.Merge("config", ApplyJson(*c, &config));
    r.Merge("config", config.Validate());
  } else {
    r.Fail("config", "required key is missing");
  }
  if (r.ok() && env_id != config.ppo.env_id) {
    r.Fail("env_id",
           absl::StrCat("\"", env_id, "\" differs from config.env_id \"", config.ppo.env_id, "\""));
  }
  if (!r.ok()) return r.status();
  if (!expected_env_id.empty() && config.ppo.env_id != expected_env_id) {
    return absl::InvalidArgumentError(absl::StrCat("model was trained on ", config.ppo.env_id,
                                                   ", not ", std::string(expected_env_id)));
  }
  const envs::EnvSpec& spec = **envs::FindEnv(config.ppo.env_id);
  absl::StatusOr<nn::Mlp> actor = MlpFromJson(r.Object("actor"));
  if (!actor.ok()) return actor.status();
  absl::StatusOr<nn::Mlp> critic = MlpFromJson(r.Object("critic"));
  if (!critic.ok()) return critic.status();
  if (actor->input_dim() != spec.obs_dim() || actor->output_dim() != spec.action_dim() ||
      critic->input_dim() != spec.obs_dim() || critic->output_dim() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("network shapes do not fit ", spec.id));
  }
  std::vector<float> log_std;
  r.Read("log_std", &log_std);
  const int latent = actor->sizes()[actor->sizes().size() - 2];
  const size_t want = config.use_sde ? static_cast<size_t>(latent) * spec.action_dim()
                                     : static_cast<size_t>(spec.action_dim());
  if (r.ok() && log_std.size() != want) {
    r.Fail("log_std", absl::StrCat("has ", log_std.size(), " values, needs ", want));
  }
  if (r.ok() &&
      !std::all_of(log_std.begin(), log_std.end(), [](float v) { return std::isfinite(v); })) {
    r.Fail("log_std", "must be finite");
  }
  std::optional<ObservationNormalizer> normalizer;
  const nlohmann::json* norm = r.Find("obs_normalizer");
  if (norm == nullptr) {
    r.Fail("obs_normalizer", "required key is missing (null for none)");
  } else if (!norm->is_null()) {
    normalizer.emplace();
    r.Merge("obs_normalizer", normalizer->FromJson(*norm));
    if (r.ok() && normalizer->stats().dim() != spec.obs_dim()) {
      r.Fail("obs_normalizer", absl::StrCat("has dimension ", normalizer->stats().dim(), ", ",
                                            spec.id, " needs ", spec.obs_dim()));
    }
  }
  double reward_scale = 1.0;
  r.Read("reward_scale", &reward_scale);
  if (r.ok() && !(reward_scale > 0.0)) {
    r.Fail("reward_scale", absl::StrCat("must be > 0, got ", reward_scale));
  }
  if (!r.ok()) return r.status();
  GaussianPpoTeacher teacher(std::move(config), *std::move(actor), *std::move(critic),
                             Eigen::Map<const Eigen::VectorXf>(log_std.data(), log_std.size()),
                             std::move(normalizer));
  teacher.set_reward_scale(reward_scale);
  return teacher;
}

}  // namespace xrl::rl
