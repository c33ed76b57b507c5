#include "core/students/continuous_policy_file.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/students/linear_regression.h"
#include "core/students/regression_tree.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

template <typename T>
absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> Boxed(absl::StatusOr<T> model) {
  if (!model.ok()) return model.status();
  return std::unique_ptr<rl::ContinuousPolicy>(std::make_unique<T>(*std::move(model)));
}

}  // namespace

absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> ContinuousPolicyFromJson(
    const nlohmann::json& j) {
  std::string format;
  util::JsonReader r(j);
  r.Read("format", &format);
  if (!r.ok()) return r.status();
  if (format == "xrl.gaussian_ppo_teacher") return Boxed(rl::GaussianPpoTeacher::FromJson(j));
  if (format == "xrl.regression_tree") return Boxed(RegressionTree::FromJson(j));
  if (format == "xrl.linear_regression") return Boxed(LinearStudent::FromJson(j));
  return absl::InvalidArgumentError(
      absl::StrCat("format: must be \"xrl.gaussian_ppo_teacher\", \"xrl.regression_tree\" or "
                   "\"xrl.linear_regression\" for a saved continuous-action policy, got \"",
                   format, "\""));
}

}  // namespace xrl::students
