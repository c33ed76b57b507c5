#include "client/flag_terms.h"

#include <algorithm>
#include <cctype>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/enum_names.h"

namespace xrl::client {
namespace {

using Terms = std::vector<std::pair<std::string, std::string>>;

// Spec field path -> the flag that sets it, per kind (the submit verbs' and pipeline's flags).
Terms FieldTerms(v1::JobSpec::KindCase kind) {
  switch (kind) {
    case v1::JobSpec::kTrain:
      return {{"train.env_id", "--env"},
              {"train.seed", "--seed"},
              {"train.timesteps", "--timesteps"},
              {"train.config.", "--config key "},
              {"train.config", "--config"}};
    case v1::JobSpec::kCollect:
      return {{"collect.teacher", "--teacher"},
              {"collect.steps", "--steps"},
              {"collect.seed", "--seed"}};
    case v1::JobSpec::kEvaluate:
      return {{"evaluate.policy", "--policy"},
              {"evaluate.episodes", "--episodes"},
              {"evaluate.seed", "--seed"}};
    case v1::JobSpec::kDistill:
      return {{"distill.dataset", "--dataset"},
              {"distill.student", "--student"},
              {"distill.method", "--method"},
              {"distill.tree.max_depth", "--max-depth"},
              {"distill.oblique.max_depth", "--max-depth"},
              {"distill.oblique.max_split_features", "--max-split-features"},
              {"distill.dagger.iterations", "--iterations"},
              {"distill.dagger.steps_per_iteration", "--steps-per-iteration"},
              {"distill.dagger.q_estimator", "--q-estimator"},
              {"distill.tune.budget", "--budget"},
              {"distill.tune.search_episodes", "--search-episodes"},
              {"distill.tune.seed", "--tune-seed"},
              {"distill.tune.exhaustive_grid", "--exhaustive-grid"},
              {"distill.tree", "--options tree"},
              {"distill.oblique", "--options oblique"},
              {"distill.logreg", "--options logreg"},
              {"distill.linear", "--options linear"},
              {"distill.dagger", "--options dagger"},
              {"distill.tune", "--options tune"}};
    case v1::JobSpec::kPipeline:
      return {{"pipeline.env_ids", "--env"},
              {"pipeline.teachers", "--teacher"},
              {"pipeline.seed", "--seed"},
              {"pipeline.timesteps", "--timesteps"},
              {"pipeline.steps", "--steps"},
              {"pipeline.episodes", "--episodes"},
              {"pipeline.depths", "--depths"},
              {"pipeline.methods", "--methods"},
              {"pipeline.logreg", "--no-logreg"},
              {"pipeline.q_estimator", "--q-estimator"},
              {"pipeline.tune.budget", "--tune-budget"},
              {"pipeline.tune.search_episodes", "--tune-search-episodes"},
              {"pipeline.tune.seed", "--tune-seed"},
              {"pipeline.tune.exhaustive_grid", "--exhaustive-grid"},
              {"pipeline.tune",
               "the tune flags (--tune-budget, --tune-search-episodes, "
               "--tune-seed, --exhaustive-grid)"}};
    default:
      return {};
  }
}

// Enum value name -> "--flag name".
Terms EnumTerms(v1::JobSpec::KindCase kind) {
  Terms terms;
  const std::string method_flag = kind == v1::JobSpec::kPipeline ? "--methods" : "--method";
  for (const std::string& name : StudentNames()) {
    absl::StatusOr<v1::Student> s = ParseStudent(name);
    if (s.ok()) terms.push_back({v1::Student_Name(*s), "--student " + name});
  }
  for (const std::string& name : MethodNames()) {
    absl::StatusOr<v1::Method> m = ParseMethod(name);
    if (m.ok()) terms.push_back({v1::Method_Name(*m), method_flag + " " + name});
  }
  for (const std::string& name : QEstimatorNames()) {
    absl::StatusOr<v1::QEstimator> q = ParseQEstimator(name);
    if (q.ok()) terms.push_back({v1::QEstimator_Name(*q), "--q-estimator " + name});
  }
  return terms;
}

bool IsWordChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.';
}

}  // namespace

std::string InFlagTerms(const std::string& message, const v1::JobSpec& spec) {
  Terms terms = FieldTerms(spec.kind_case());
  for (auto& term : EnumTerms(spec.kind_case())) terms.push_back(std::move(term));
  std::stable_sort(terms.begin(), terms.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  std::string out;
  size_t at = 0;
  while (at < message.size()) {
    bool replaced = false;
    // A term starts a word and, unless it ends in '.', ends one.
    if (at == 0 || !IsWordChar(message[at - 1])) {
      for (const auto& [from, to] : terms) {
        if (message.compare(at, from.size(), from) != 0) continue;
        const size_t end = at + from.size();
        if (from.back() != '.' && end < message.size() && IsWordChar(message[end]) &&
            !(message[end] == '.' && (end + 1 == message.size() || message[end + 1] == ' '))) {
          continue;
        }
        out += to;
        at = end;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += message[at++];
  }
  return out;
}

absl::Status InFlagTerms(const absl::Status& status, const v1::JobSpec& spec) {
  if (status.ok()) return status;
  return absl::Status(status.code(), InFlagTerms(std::string(status.message()), spec));
}

}  // namespace xrl::client
