#include "core/rl/ppo_teacher.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/rl/categorical.h"
#include "core/util/file_io.h"
#include "core/util/json_parse.h"

namespace xrl::rl {
namespace {

constexpr char kFormatName[] = "xrl.ppo_teacher";

}  // namespace

PpoTeacher::PpoTeacher(PpoConfig config, nn::Mlp actor, nn::Mlp critic,
                       std::optional<ObservationNormalizer> normalizer)
    : PpoTeacherBase(std::move(config), std::move(actor), std::move(critic),
                     std::move(normalizer)) {}

int PpoTeacher::Act(std::span<const float> obs) const {
  const Eigen::MatrixXf logits = ActorOutput(obs);
  return ArgMax({logits.data(), static_cast<size_t>(logits.size())});
}

void PpoTeacher::ActionProbabilities(std::span<const float> obs, std::span<double> probs) const {
  const Eigen::MatrixXf log_p = LogSoftmax<float>(ActorOutput(obs));
  for (int a = 0; a < num_actions(); ++a) probs[a] = std::exp(static_cast<double>(log_p(a, 0)));
}

bool PpoTeacher::ActionLogits(std::span<const float> obs, std::span<double> logits) const {
  const Eigen::MatrixXf z = ActorOutput(obs);
  for (int a = 0; a < num_actions(); ++a) logits[a] = z(a, 0);
  return true;
}

nlohmann::json PpoTeacher::ToJson() const { return SharedJson(kFormatName, kFormatVersion); }

absl::StatusOr<PpoTeacher> PpoTeacher::FromJson(const nlohmann::json& j,
                                                std::string_view expected_env_id) {
  absl::StatusOr<Parts> parts =
      ReadShared(j, kFormatName, kFormatVersion, "PPO teacher", expected_env_id, nullptr);
  if (!parts.ok()) return parts.status();
  PpoTeacher teacher(std::move(parts->config), std::move(parts->actor), std::move(parts->critic),
                     std::move(parts->normalizer));
  teacher.set_reward_scale(parts->reward_scale);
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
