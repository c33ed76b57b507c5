#include "client/enum_names.h"

#include <span>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace xrl::client {
namespace {

// One table per enum: the only place a name is spelled.
template <typename E>
using NameTable = std::span<const std::pair<E, const char*>>;

constexpr std::pair<v1::JobState, const char*> kStates[] = {{v1::QUEUED, "QUEUED"},
                                                            {v1::RUNNING, "RUNNING"},
                                                            {v1::SUCCEEDED, "SUCCEEDED"},
                                                            {v1::FAILED, "FAILED"},
                                                            {v1::CANCELLED, "CANCELLED"}};
constexpr std::pair<v1::Student, const char*> kStudents[] = {{v1::STUDENT_TREE, "tree"},
                                                             {v1::STUDENT_LOGREG, "logreg"},
                                                             {v1::STUDENT_LINEAR, "linear"},
                                                             {v1::STUDENT_OBLIQUE, "oblique"}};
constexpr std::pair<v1::Method, const char*> kMethods[] = {{v1::METHOD_BC, "bc"},
                                                           {v1::METHOD_DAGGER, "dagger"},
                                                           {v1::METHOD_VIPER, "viper"},
                                                           {v1::METHOD_TUNE, "tune"}};
constexpr std::pair<v1::QEstimator, const char*> kQEstimators[] = {
    {v1::Q_ESTIMATOR_CRITIC, "critic"}, {v1::Q_ESTIMATOR_ROLLOUT, "rollout"}};
constexpr std::pair<v1::JobView, const char*> kViews[] = {{v1::JOB_VIEW_BASIC, "basic"},
                                                          {v1::JOB_VIEW_FULL, "full"}};

template <typename E>
std::string NameOf(NameTable<E> table, E value, const char* fallback) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return fallback;
}

template <typename E>
std::vector<std::string> Names(NameTable<E> table) {
  std::vector<std::string> names;
  for (const auto& [v, name] : table) names.push_back(name);
  return names;
}

template <typename E>
absl::StatusOr<E> Parse(NameTable<E> table, std::string_view name, const char* what) {
  for (const auto& [v, n] : table) {
    if (name == n) return v;
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown ", what, " '", std::string(name),
                                                 "' (allowed: ", absl::StrJoin(Names(table), ", "),
                                                 ")"));
}

}  // namespace

std::string StateName(v1::JobState state) {
  return NameOf<v1::JobState>(kStates, state, "UNSPECIFIED");
}
std::string StudentName(v1::Student student) {
  return NameOf<v1::Student>(kStudents, student, "-");
}
std::string MethodName(v1::Method method) { return NameOf<v1::Method>(kMethods, method, "-"); }
std::string ViewName(v1::JobView view) { return NameOf<v1::JobView>(kViews, view, "-"); }
std::string QEstimatorName(v1::QEstimator q) {
  return NameOf<v1::QEstimator>(kQEstimators, q, "-");
}

absl::StatusOr<v1::JobState> ParseState(std::string_view name) {
  return Parse<v1::JobState>(kStates, name, "state");
}
absl::StatusOr<v1::Student> ParseStudent(std::string_view name) {
  return Parse<v1::Student>(kStudents, name, "student");
}
absl::StatusOr<v1::Method> ParseMethod(std::string_view name) {
  return Parse<v1::Method>(kMethods, name, "method");
}
absl::StatusOr<v1::JobView> ParseView(std::string_view name) {
  return Parse<v1::JobView>(kViews, name, "view");
}
absl::StatusOr<v1::QEstimator> ParseQEstimator(std::string_view name) {
  return Parse<v1::QEstimator>(kQEstimators, name, "q estimator");
}

std::vector<std::string> StateNames() { return Names<v1::JobState>(kStates); }
std::vector<std::string> StudentNames() { return Names<v1::Student>(kStudents); }
std::vector<std::string> MethodNames() { return Names<v1::Method>(kMethods); }
std::vector<std::string> ViewNames() { return Names<v1::JobView>(kViews); }
std::vector<std::string> QEstimatorNames() { return Names<v1::QEstimator>(kQEstimators); }

std::vector<std::string> JobKindNames() {
  return {"train", "collect", "distill", "evaluate", "pipeline", "upload", "import"};
}

}  // namespace xrl::client
