#include "core/rl/ppo_teacher.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/categorical.h"
#include "core/util/file_io.h"

namespace xrl::rl {
namespace {

constexpr char kFormatName[] = "xrl.ppo_teacher";

nlohmann::json MlpToJson(const nn::Mlp& mlp) {
  const auto& p = mlp.params();
  return {{"sizes", mlp.sizes()},
          {"activation", mlp.activation() == nn::Activation::kTanh ? "tanh" : "relu"},
          {"params", std::vector<float>(p.data(), p.data() + p.size())}};
}

absl::StatusOr<nn::Mlp> MlpFromJson(const nlohmann::json& j, const char* name) {
  try {
    const std::vector<int> sizes = j.at("sizes").get<std::vector<int>>();
    const std::string activation = j.at("activation").get<std::string>();
    const std::vector<float> params = j.at("params").get<std::vector<float>>();
    if (sizes.size() < 2 || (activation != "tanh" && activation != "relu")) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": bad sizes or activation"));
    }
    for (int s : sizes) {
      if (s < 1 || s > 4096)
        return absl::InvalidArgumentError(absl::StrCat(name, ": bad layer size"));
    }
    nn::Mlp mlp(sizes.front(), std::vector<int>(sizes.begin() + 1, sizes.end() - 1), sizes.back(),
                activation == "tanh" ? nn::Activation::kTanh : nn::Activation::kRelu);
    if (static_cast<int>(params.size()) != mlp.num_params()) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, ": has ", params.size(), " parameters, its sizes need ", mlp.num_params()));
    }
    mlp.params() = Eigen::Map<const Eigen::VectorXf>(params.data(), mlp.num_params());
    return mlp;
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", e.what()));
  }
}

}  // namespace

PpoTeacher::PpoTeacher(PpoConfig config, nn::Mlp actor, nn::Mlp critic,
                       std::optional<ObservationNormalizer> normalizer)
    : config_(std::move(config)),
      actor_(std::move(actor)),
      critic_(std::move(critic)),
      normalizer_(std::move(normalizer)) {}

Eigen::MatrixXf PpoTeacher::Prepare(std::span<const float> obs) const {
  Eigen::MatrixXf x(obs.size(), 1);
  if (normalizer_.has_value()) {
    normalizer_->Normalize(obs, {x.data(), obs.size()});
  } else {
    for (size_t i = 0; i < obs.size(); ++i) x(i, 0) = obs[i];
  }
  return x;
}

int PpoTeacher::Act(std::span<const float> obs) const {
  Eigen::MatrixXf logits;
  actor_.Forward(Prepare(obs), &logits);
  return ArgMax({logits.data(), static_cast<size_t>(logits.size())});
}

void PpoTeacher::ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
  Eigen::MatrixXf logits;
  actor_.Forward(Prepare(obs), &logits);
  const Eigen::MatrixXf log_p = LogSoftmax<float>(logits);
  for (int a = 0; a < num_actions(); ++a) probs[a] = std::exp(static_cast<double>(log_p(a, 0)));
}

double PpoTeacher::Value(std::span<const float> obs) const {
  Eigen::MatrixXf v;
  critic_.Forward(Prepare(obs), &v);
  return v(0, 0);
}

bool PpoTeacher::Equal(const PpoTeacher& other) const {
  auto same_mlp = [](const nn::Mlp& a, const nn::Mlp& b) {
    return a.sizes() == b.sizes() && a.activation() == b.activation() &&
           a.params().size() == b.params().size() &&
           (a.params().array() == b.params().array()).all();
  };
  if (!same_mlp(actor_, other.actor_) || !same_mlp(critic_, other.critic_)) return false;
  if (normalizer_.has_value() != other.normalizer_.has_value()) return false;
  if (normalizer_.has_value()) {
    const RunningMeanStd& a = normalizer_->stats();
    const RunningMeanStd& b = other.normalizer_->stats();
    if (a.mean() != b.mean() || a.var() != b.var() || a.count() != b.count()) return false;
  }
  return env_id() == other.env_id() && reward_scale_ == other.reward_scale_;
}

nlohmann::json PpoTeacher::ToJson() const {
  nlohmann::json j = {{"format", kFormatName},      {"version", kFormatVersion},
                      {"env_id", config_.env_id},   {"config", rl::ToJson(config_)},
                      {"actor", MlpToJson(actor_)}, {"critic", MlpToJson(critic_)}};
  j["obs_normalizer"] = normalizer_.has_value() ? normalizer_->ToJson() : nlohmann::json(nullptr);
  j["reward_scale"] = reward_scale_;
  return j;
}

absl::StatusOr<PpoTeacher> PpoTeacher::FromJson(const nlohmann::json& j,
                                                std::string_view expected_env_id) {
  if (!j.is_object() || j.value("format", "") != kFormatName) {
    return absl::InvalidArgumentError("not an xrl PPO teacher model (format != xrl.ppo_teacher)");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() != kFormatVersion) {
    return absl::InvalidArgumentError(absl::StrCat("unsupported PPO teacher format version ",
                                                   j.value("version", nlohmann::json()).dump(),
                                                   "; this build reads version ", kFormatVersion));
  }
  PpoConfig config;
  if (!j.contains("config")) return absl::InvalidArgumentError("model has no 'config'");
  if (absl::Status s = ApplyJson(j["config"], &config); !s.ok()) return s;
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (!expected_env_id.empty() && config.env_id != expected_env_id) {
    return absl::InvalidArgumentError(absl::StrCat("model was trained on ", config.env_id, ", not ",
                                                   std::string(expected_env_id)));
  }
  const envs::EnvSpec& spec = **envs::FindEnv(config.env_id);
  absl::StatusOr<nn::Mlp> actor = MlpFromJson(j.value("actor", nlohmann::json()), "actor");
  if (!actor.ok()) return actor.status();
  absl::StatusOr<nn::Mlp> critic = MlpFromJson(j.value("critic", nlohmann::json()), "critic");
  if (!critic.ok()) return critic.status();
  if (actor->input_dim() != spec.obs_dim() || actor->output_dim() != spec.num_actions() ||
      critic->input_dim() != spec.obs_dim() || critic->output_dim() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("network shapes do not fit ", spec.id, " (obs ",
                                                   spec.obs_dim(), ", actions ", spec.num_actions(),
                                                   ")"));
  }
  std::optional<ObservationNormalizer> normalizer;
  if (j.contains("obs_normalizer") && !j["obs_normalizer"].is_null()) {
    normalizer.emplace();
    if (absl::Status s = normalizer->FromJson(j["obs_normalizer"]); !s.ok()) return s;
    if (normalizer->stats().dim() != spec.obs_dim()) {
      return absl::InvalidArgumentError("observation normaliser has the wrong dimension");
    }
  }
  PpoTeacher teacher(std::move(config), *std::move(actor), *std::move(critic),
                     std::move(normalizer));
  // Optional: models saved before it was recorded were trained on raw rewards or have no scale.
  if (j.contains("reward_scale")) {
    if (!j["reward_scale"].is_number() || !(j["reward_scale"].get<double>() > 0.0)) {
      return absl::InvalidArgumentError("reward_scale must be a positive number");
    }
    teacher.set_reward_scale(j["reward_scale"].get<double>());
  }
  return teacher;
}

absl::Status PpoTeacher::Save(const std::string& path) const {
  return util::WriteFileAtomically(path, ToJson().dump());
}

absl::StatusOr<PpoTeacher> PpoTeacher::Load(const std::string& path,
                                            std::string_view expected_env_id) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "' is not valid JSON"));
  }
  absl::StatusOr<PpoTeacher> teacher = FromJson(j, expected_env_id);
  if (!teacher.ok()) {
    return absl::Status(teacher.status().code(),
                        absl::StrCat("'", path, "': ", teacher.status().message()));
  }
  return teacher;
}

}  // namespace xrl::rl
