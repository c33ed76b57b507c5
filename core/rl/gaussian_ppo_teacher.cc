#include "core/rl/gaussian_ppo_teacher.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/gaussian.h"

namespace xrl::rl {
namespace {

constexpr char kFormatName[] = "xrl.gaussian_ppo_teacher";

}  // namespace

GaussianPpoTeacher::GaussianPpoTeacher(GaussianPpoConfig config, nn::Mlp actor, nn::Mlp critic,
                                       Eigen::VectorXf log_std,
                                       std::optional<ObservationNormalizer> normalizer)
    : PpoTeacherBase(std::move(config), std::move(actor), std::move(critic), std::move(normalizer)),
      log_std_(std::move(log_std)) {
  const envs::EnvSpec& spec = **envs::FindEnv(env_id());  // precondition: valid
  low_ = spec.action_box.low;
  high_ = spec.action_box.high;
}

void GaussianPpoTeacher::Mean(std::span<const float> obs, std::span<float> mean) const {
  const Eigen::MatrixXf out = ActorOutput(obs);
  for (int k = 0; k < action_dim(); ++k) mean[k] = out(k, 0);
}

void GaussianPpoTeacher::Act(std::span<const float> obs, std::span<float> action) const {
  Mean(obs, action);
  for (int k = 0; k < action_dim(); ++k) action[k] = std::clamp(action[k], low_[k], high_[k]);
}

std::vector<float> GaussianPpoTeacher::LogSigma(std::span<const float> obs) const {
  if (!config().use_sde) {
    return std::vector<float>(log_std_.data(), log_std_.data() + log_std_.size());
  }
  Eigen::MatrixXf out;
  nn::MlpCache<float> cache;
  actor().Forward(Prepare(obs), &out, &cache);
  const Eigen::MatrixXf& latent = cache.inputs.back();
  const Eigen::Map<const Eigen::MatrixXf> log_std(log_std_.data(), latent.rows(), action_dim());
  const Eigen::MatrixXf log_sigma = SdeLogSigma(latent, log_std);
  return std::vector<float>(log_sigma.data(), log_sigma.data() + log_sigma.size());
}

bool GaussianPpoTeacher::Equal(const GaussianPpoTeacher& other) const {
  return SameModel(other) && config() == other.config() &&
         log_std_.size() == other.log_std_.size() &&
         (log_std_.array() == other.log_std_.array()).all();
}

nlohmann::json GaussianPpoTeacher::ToJson() const {
  nlohmann::json j = SharedJson(kFormatName, kFormatVersion);
  j["log_std"] = std::vector<float>(log_std_.data(), log_std_.data() + log_std_.size());
  return j;
}

absl::StatusOr<GaussianPpoTeacher> GaussianPpoTeacher::FromJson(const nlohmann::json& j,
                                                                std::string_view expected_env_id) {
  std::vector<float> log_std;
  const auto read_log_std = [&](util::JsonReader& r, const GaussianPpoConfig& config,
                                const envs::EnvSpec& spec, const nn::Mlp& actor) {
    r.Read("log_std", &log_std);
    const int latent = actor.sizes()[actor.sizes().size() - 2];
    const size_t want = config.use_sde ? static_cast<size_t>(latent) * spec.action_dim()
                                       : static_cast<size_t>(spec.action_dim());
    if (r.ok() && log_std.size() != want) {
      r.Fail("log_std", absl::StrCat("has ", log_std.size(), " values, needs ", want));
    }
    if (r.ok() &&
        !std::all_of(log_std.begin(), log_std.end(), [](float v) { return std::isfinite(v); })) {
      r.Fail("log_std", "must be finite");
    }
  };
  absl::StatusOr<Parts> parts = ReadShared(j, kFormatName, kFormatVersion, "Gaussian PPO teacher",
                                           expected_env_id, read_log_std);
  if (!parts.ok()) return parts.status();
  GaussianPpoTeacher teacher(std::move(parts->config), std::move(parts->actor),
                             std::move(parts->critic),
                             Eigen::Map<const Eigen::VectorXf>(log_std.data(), log_std.size()),
                             std::move(parts->normalizer));
  teacher.set_reward_scale(parts->reward_scale);
  return teacher;
}

}  // namespace xrl::rl
