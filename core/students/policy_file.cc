#include "core/students/policy_file.h"

#include <array>

#include "absl/strings/str_cat.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_teacher.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"
#include "core/util/file_io.h"
#include "core/util/json_parse.h"
#include "core/util/json_reader.h"

namespace xrl::students {
namespace {

template <typename Space>
using Loaded = absl::StatusOr<std::unique_ptr<typename Space::Policy>>;

// Reads one model type and boxes it as its kind's policy.
template <typename Space, typename T>
Loaded<Space> Read(const nlohmann::json& j) {
  absl::StatusOr<T> model = T::FromJson(j);
  if (!model.ok()) return model.status();
  return std::unique_ptr<typename Space::Policy>(std::make_unique<T>(*std::move(model)));
}

template <typename Space>
struct Format {
  const char* name;
  Loaded<Space> (*read)(const nlohmann::json&);
};

// Every saved format of each kind: teacher, tree, linear model.
template <typename Space>
constexpr std::array<Format<Space>, 3> kFormats = {
    Format<Space>{"xrl.ppo_teacher", Read<Space, rl::PpoTeacher>},
    Format<Space>{"xrl.decision_tree", Read<Space, DecisionTree>},
    Format<Space>{"xrl.logistic_regression", Read<Space, LogisticRegression>}};
template <>
constexpr std::array<Format<rl::Box>, 3> kFormats<rl::Box> = {
    Format<rl::Box>{"xrl.gaussian_ppo_teacher", Read<rl::Box, rl::GaussianPpoTeacher>},
    Format<rl::Box>{"xrl.regression_tree", Read<rl::Box, RegressionTree>},
    Format<rl::Box>{"xrl.linear_regression", Read<rl::Box, LinearStudent>}};

}  // namespace

template <rl::ActionSpace Space>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> PolicyFromJson(const nlohmann::json& j) {
  std::string format;
  util::JsonReader r(j);
  r.Read("format", &format);
  if (!r.ok()) return r.status();
  for (const Format<Space>& f : kFormats<Space>) {
    if (format == f.name) return f.read(j);
  }
  const auto& k = kFormats<Space>;
  return absl::InvalidArgumentError(
      absl::StrCat("format: must be \"", k[0].name, "\", \"", k[1].name, "\" or \"", k[2].name,
                   "\" for a saved ", Space::kContinuous ? "continuous-action policy" : "policy",
                   ", got \"", format, "\""));
}

template <rl::ActionSpace Space>
absl::StatusOr<std::unique_ptr<typename Space::Policy>> LoadPolicy(const std::string& path) {
  absl::StatusOr<std::string> text = util::ReadFile(path);
  if (!text.ok()) return text.status();
  absl::StatusOr<nlohmann::json> j = util::ParseJson(*text, absl::StrCat("'", path, "'"));
  if (!j.ok()) return j.status();
  return PolicyFromJson<Space>(*j);
}

template absl::StatusOr<std::unique_ptr<rl::Policy>> PolicyFromJson<rl::Discrete>(
    const nlohmann::json&);
template absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> PolicyFromJson<rl::Box>(
    const nlohmann::json&);
template absl::StatusOr<std::unique_ptr<rl::Policy>> LoadPolicy<rl::Discrete>(const std::string&);
template absl::StatusOr<std::unique_ptr<rl::ContinuousPolicy>> LoadPolicy<rl::Box>(
    const std::string&);

}  // namespace xrl::students
