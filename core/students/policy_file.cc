#include "core/students/policy_file.h"

#include "absl/strings/str_cat.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/decision_tree.h"
#include "core/students/logistic_regression.h"
#include "core/util/file_io.h"
#include "core/util/json_parse.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

template <typename T>
absl::StatusOr<std::unique_ptr<rl::Policy>> Boxed(absl::StatusOr<T> model) {
  if (!model.ok()) return model.status();
  return std::unique_ptr<rl::Policy>(std::make_unique<T>(*std::move(model)));
}

}  // namespace

absl::StatusOr<std::unique_ptr<rl::Policy>> PolicyFromJson(const nlohmann::json& j) {
  std::string format;
  util::JsonReader r(j);
  r.Read("format", &format);
  if (!r.ok()) return r.status();
  if (format == "xrl.ppo_teacher") return Boxed(rl::PpoTeacher::FromJson(j));
  if (format == "xrl.decision_tree") return Boxed(DecisionTree::FromJson(j));
  if (format == "xrl.logistic_regression") return Boxed(LogisticRegression::FromJson(j));
  return absl::InvalidArgumentError(absl::StrCat(
      "format: must be \"xrl.ppo_teacher\", \"xrl.decision_tree\" or \"xrl.logistic_regression\" "
      "for a saved policy, got \"",
      format, "\""));
}

absl::StatusOr<std::unique_ptr<rl::Policy>> LoadPolicy(const std::string& path) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  absl::StatusOr<nlohmann::json> j = util::ParseJson(*text, absl::StrCat("'", path, "'"));
  if (!j.ok()) return j.status();
  return PolicyFromJson(*j);
}

}  // namespace xrl::students
