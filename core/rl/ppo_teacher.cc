#include "core/rl/ppo_teacher.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/categorical.h"
#include "core/rl/mlp_json.h"
#include "core/util/file_io.h"
#include "core/util/json_parse.h"
#include "core/util/json_reader.h"

namespace xrl::rl {
namespace {

constexpr char kFormatName[] = "xrl.ppo_teacher";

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

bool PpoTeacher::ActionLogits(std::span<const float> obs, std::span<double> logits) const {
  Eigen::MatrixXf z;
  actor_.Forward(Prepare(obs), &z);
  for (int a = 0; a < num_actions(); ++a) logits[a] = z(a, 0);
  return true;
}

double PpoTeacher::Value(std::span<const float> obs) const {
  Eigen::MatrixXf v;
  critic_.Forward(Prepare(obs), &v);
  return v(0, 0);
}

bool PpoTeacher::Equal(const PpoTeacher& other) const {
  if (!SameMlp(actor_, other.actor_) || !SameMlp(critic_, other.critic_)) return false;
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
  util::JsonReader r(j);
  r.ReadHeader(kFormatName, kFormatVersion, "PPO teacher");
  // The top-level env_id repeats config.env_id (for readers of the file); the config's counts.
  std::string env_id;
  r.Read("env_id", &env_id);
  PpoConfig config;
  if (const nlohmann::json* c = r.Find("config"); c != nullptr) {
    r.Merge("config", ApplyJson(*c, &config));
    r.Merge("config", config.Validate());
  } else {
    r.Fail("config", "required key is missing");
  }
  if (r.ok() && env_id != config.env_id) {
    r.Fail("env_id",
           absl::StrCat("\"", env_id, "\" differs from config.env_id \"", config.env_id, "\""));
  }
  if (!r.ok()) return r.status();
  if (!expected_env_id.empty() && config.env_id != expected_env_id) {
    return absl::InvalidArgumentError(absl::StrCat("model was trained on ", config.env_id, ", not ",
                                                   std::string(expected_env_id)));
  }
  const envs::EnvSpec& spec = **envs::FindEnv(config.env_id);
  absl::StatusOr<nn::Mlp> actor = MlpFromJson(r.Object("actor"));
  if (!actor.ok()) return actor.status();
  absl::StatusOr<nn::Mlp> critic = MlpFromJson(r.Object("critic"));
  if (!critic.ok()) return critic.status();
  if (actor->input_dim() != spec.obs_dim() || actor->output_dim() != spec.num_actions() ||
      critic->input_dim() != spec.obs_dim() || critic->output_dim() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("network shapes do not fit ", spec.id, " (obs ",
                                                   spec.obs_dim(), ", actions ", spec.num_actions(),
                                                   ")"));
  }
  // Required, null when the config does not normalise observations.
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
  // Optional: models saved before it was recorded were trained on raw rewards or have no scale.
  double reward_scale = 1.0;
  if (r.ReadOptional("reward_scale", &reward_scale) && !(reward_scale > 0.0)) {
    r.Fail("reward_scale", absl::StrCat("must be > 0, got ", reward_scale));
  }
  if (!r.ok()) return r.status();
  PpoTeacher teacher(std::move(config), *std::move(actor), *std::move(critic),
                     std::move(normalizer));
  teacher.set_reward_scale(reward_scale);
  return teacher;
}

absl::Status PpoTeacher::Save(const std::string& path) const {
  return util::WriteFileAtomically(path, ToJson().dump());
}

absl::StatusOr<PpoTeacher> PpoTeacher::Load(const std::string& path,
                                            std::string_view expected_env_id) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  absl::StatusOr<nlohmann::json> j = util::ParseJson(*text, absl::StrCat("'", path, "'"));
  if (!j.ok()) return j.status();
  absl::StatusOr<PpoTeacher> teacher = FromJson(*j, expected_env_id);
  if (!teacher.ok()) {
    return absl::Status(teacher.status().code(),
                        absl::StrCat("'", path, "': ", teacher.status().message()));
  }
  return teacher;
}

}  // namespace xrl::rl
