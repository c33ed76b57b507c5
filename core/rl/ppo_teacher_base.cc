#include "core/rl/ppo_teacher_base.h"

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/rl/mlp_json.h"

namespace xrl::rl {

template <ActionSpace S>
PpoTeacherBase<S>::PpoTeacherBase(Config config, nn::Mlp actor, nn::Mlp critic,
                                  std::optional<ObservationNormalizer> normalizer)
    : config_(std::move(config)),
      actor_(std::move(actor)),
      critic_(std::move(critic)),
      normalizer_(std::move(normalizer)) {}

template <ActionSpace S>
Eigen::MatrixXf PpoTeacherBase<S>::Prepare(std::span<const float> obs) const {
  Eigen::MatrixXf x(obs.size(), 1);
  if (normalizer_.has_value()) {
    normalizer_->Normalize(obs, {x.data(), obs.size()});
  } else {
    for (size_t i = 0; i < obs.size(); ++i) x(i, 0) = obs[i];
  }
  return x;
}

template <ActionSpace S>
Eigen::MatrixXf PpoTeacherBase<S>::ActorOutput(std::span<const float> obs) const {
  Eigen::MatrixXf out;
  actor_.Forward(Prepare(obs), &out);
  return out;
}

template <ActionSpace S>
double PpoTeacherBase<S>::Value(std::span<const float> obs) const {
  Eigen::MatrixXf v;
  critic_.Forward(Prepare(obs), &v);
  return v(0, 0);
}

template <ActionSpace S>
bool PpoTeacherBase<S>::SameModel(const PpoTeacherBase& other) const {
  if (!SameMlp(actor_, other.actor_) || !SameMlp(critic_, other.critic_)) return false;
  if (normalizer_.has_value() != other.normalizer_.has_value()) return false;
  if (normalizer_.has_value()) {
    const RunningMeanStd& a = normalizer_->stats();
    const RunningMeanStd& b = other.normalizer_->stats();
    if (a.mean() != b.mean() || a.var() != b.var() || a.count() != b.count()) return false;
  }
  return env_id() == other.env_id() && reward_scale_ == other.reward_scale_;
}

template <ActionSpace S>
nlohmann::json PpoTeacherBase<S>::SharedJson(const char* format, int version) const {
  nlohmann::json j = {{"format", format},           {"version", version},
                      {"env_id", env_id()},         {"config", rl::ToJson(config_)},
                      {"actor", MlpToJson(actor_)}, {"critic", MlpToJson(critic_)}};
  j["obs_normalizer"] = normalizer_.has_value() ? normalizer_->ToJson() : nlohmann::json(nullptr);
  j["reward_scale"] = reward_scale_;
  return j;
}

template <ActionSpace S>
absl::StatusOr<typename PpoTeacherBase<S>::Parts> PpoTeacherBase<S>::ReadShared(
    const nlohmann::json& j, const char* format, int version, const char* what,
    std::string_view expected_env_id,
    const std::function<void(util::JsonReader&, const Config&, const envs::EnvSpec&,
                             const nn::Mlp& actor)>& read_extra) {
  util::JsonReader r(j);
  r.ReadHeader(format, version, what);
  // The top-level env_id repeats the config's (for readers of the file); the config's counts.
  std::string env_id;
  r.Read("env_id", &env_id);
  Config config;
  if (const nlohmann::json* c = r.Find("config"); c != nullptr) {
    r.Merge("config", ApplyJson(*c, &config));
    r.Merge("config", config.Validate());
  } else {
    r.Fail("config", "required key is missing");
  }
  const std::string& config_env_id = PpoKind<S>::Shared(config).env_id;
  if (r.ok() && env_id != config_env_id) {
    r.Fail("env_id",
           absl::StrCat("\"", env_id, "\" differs from config.env_id \"", config_env_id, "\""));
  }
  if (!r.ok()) return r.status();
  if (!expected_env_id.empty() && config_env_id != expected_env_id) {
    return absl::InvalidArgumentError(absl::StrCat("model was trained on ", config_env_id, ", not ",
                                                   std::string(expected_env_id)));
  }
  const envs::EnvSpec& spec = **envs::FindEnv(config_env_id);
  absl::StatusOr<nn::Mlp> actor = MlpFromJson(r.Object("actor"));
  if (!actor.ok()) return actor.status();
  absl::StatusOr<nn::Mlp> critic = MlpFromJson(r.Object("critic"));
  if (!critic.ok()) return critic.status();
  const int outputs = PpoKind<S>::PolicyOutputs(spec);
  if (actor->input_dim() != spec.obs_dim() || actor->output_dim() != outputs ||
      critic->input_dim() != spec.obs_dim() || critic->output_dim() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("network shapes do not fit ", spec.id, " (obs ",
                                                   spec.obs_dim(), ", actions ", outputs, ")"));
  }
  if (read_extra) read_extra(r, config, spec, *actor);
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
  return Parts{std::move(config), *std::move(actor), *std::move(critic), std::move(normalizer),
               reward_scale};
}

template class PpoTeacherBase<Discrete>;
template class PpoTeacherBase<Box>;

}  // namespace xrl::rl
