#include "core/report/report_input.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "core/explain/tree_export.h"
#include "core/tune/best_start.h"
#include "core/util/shortest_double.h"

namespace xrl::report {
namespace {

nlohmann::json Optional(const std::optional<double>& v) {
  return v.has_value() ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string Cell(const std::optional<double>& v) {
  return v.has_value() ? util::ShortestDouble(*v) : "";
}

}  // namespace

const AgentResult* EnvResults::Find(const std::string& name) const {
  for (const AgentResult& a : agents) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

nlohmann::json ToJson(const AgentResult& a) {
  nlohmann::json j = {{"name", a.name},
                      {"label", a.label},
                      {"method", a.method},
                      {"model_job", a.model_job},
                      {"evaluate_job", a.evaluate_job},
                      {"episodes", a.episodes},
                      {"mean_return", a.mean_return},
                      {"std_return", a.std_return},
                      {"min_return", a.min_return},
                      {"max_return", a.max_return},
                      {"fidelity", Optional(a.fidelity)},
                      {"train_accuracy", Optional(a.train_accuracy)},
                      {"n_leaves", a.n_leaves},
                      {"depth", a.depth},
                      {"max_depth", a.max_depth},
                      {"fit_seconds", a.fit_seconds}};
  // Only tuned trees have it, so results of pipelines without tuning keep their bytes.
  if (a.search_return.has_value()) j["search_return"] = *a.search_return;
  // Likewise only continuous-action students have these.
  if (a.action_mae.has_value()) j["action_mae"] = *a.action_mae;
  if (a.action_r_squared.has_value()) j["action_r_squared"] = *a.action_r_squared;
  if (a.train_mae.has_value()) j["train_mae"] = *a.train_mae;
  if (a.train_r_squared.has_value()) j["train_r_squared"] = *a.train_r_squared;
  return j;
}

nlohmann::json ToJson(const EnvResults& e) {
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentResult& a : e.agents) agents.push_back(ToJson(a));
  nlohmann::json trees = nlohmann::json::object();
  for (const auto& [name, tree] : e.trees) trees[name] = explain::TreeRulesJson(tree);
  nlohmann::json j = {
      {"env_id", e.env_id},
      {"teacher_timesteps", e.teacher_timesteps},
      {"dataset_rows", e.dataset_rows},
      {"agents", agents},
      {"tree_rules", trees},
      {"logreg", e.logreg.has_value() ? e.logreg->ToJson() : nlohmann::json(nullptr)}};
  // Only pipelines given a teacher name its source, so the others keep their bytes.
  if (!e.teacher_source.empty()) j["teacher_source"] = e.teacher_source;
  // Only pipelines with tuned trees have starts, so the others keep their bytes.
  if (!e.tune_starts.empty()) {
    nlohmann::json starts = nlohmann::json::object();
    for (const auto& [name, tree] : e.tune_starts) starts[name] = explain::TreeRulesJson(tree);
    j["tune_start_rules"] = starts;
  }
  // Per tuned tree with any start figure: the winning start's kind ("imitation" unless
  // tune_start_kinds says otherwise) and its search return before tuning (null if unrecorded).
  std::set<std::string> tuned;
  for (const auto& [name, tree] : e.tune_starts) tuned.insert(name);
  for (const auto& [name, kind] : e.tune_start_kinds) tuned.insert(name);
  for (const auto& [name, r] : e.tune_start_search_returns) tuned.insert(name);
  if (!tuned.empty()) {
    nlohmann::json winners = nlohmann::json::object();
    for (const std::string& name : tuned) {
      auto kind = e.tune_start_kinds.find(name);
      auto search = e.tune_start_search_returns.find(name);
      winners[name] = {
          {"kind", kind != e.tune_start_kinds.end() && !kind->second.empty()
                       ? kind->second
                       : std::string(tune::StartKindName(tune::StartKind::kImitation))},
          {"start_search_return", search != e.tune_start_search_returns.end()
                                      ? nlohmann::json(search->second)
                                      : nlohmann::json(nullptr)}};
    }
    j["tune_start"] = winners;
  }
  if (!e.regression_trees.empty() || e.linear.has_value()) {
    nlohmann::json rules = nlohmann::json::object();
    for (const auto& [name, tree] : e.regression_trees) {
      rules[name] = explain::TreeRulesJson(tree);
    }
    j["regression_tree_rules"] = rules;
    j["linear"] = e.linear.has_value() ? e.linear->ToJson() : nlohmann::json(nullptr);
  }
  return j;
}

nlohmann::json ToJson(const ReportInput& r) {
  nlohmann::json envs = nlohmann::json::array();
  for (const EnvResults& e : r.envs) envs.push_back(ToJson(e));
  return {{"format", "xrl.pipeline_results"},
          {"version", 1},
          {"title", r.title},
          {"command", r.command},
          {"seed", r.seed},
          {"wall_seconds", r.wall_seconds},
          {"envs", envs}};
}

std::string ResultsCsv(const ReportInput& r) {
  std::string out =
      "env_id,agent,label,method,episodes,mean_return,std_return,min_return,max_return,fidelity,"
      "train_accuracy,n_leaves,depth,fit_seconds,model_job,evaluate_job,action_mae,action_r_"
      "squared,"
      "train_mae,train_r_squared\n";
  for (const EnvResults& e : r.envs) {
    for (const AgentResult& a : e.agents) {
      absl::StrAppend(&out, e.env_id, ",", a.name, ",\"", a.label, "\",", a.method, ",", a.episodes,
                      ",", util::ShortestDouble(a.mean_return), ",",
                      util::ShortestDouble(a.std_return), ",", util::ShortestDouble(a.min_return),
                      ",", util::ShortestDouble(a.max_return), ",", Cell(a.fidelity), ",",
                      Cell(a.train_accuracy), ",", a.n_leaves > 0 ? std::to_string(a.n_leaves) : "",
                      ",", a.n_leaves > 0 ? std::to_string(a.depth) : "", ",",
                      util::ShortestDouble(a.fit_seconds), ",", a.model_job, ",", a.evaluate_job,
                      ",", Cell(a.action_mae), ",", Cell(a.action_r_squared), ",",
                      Cell(a.train_mae), ",", Cell(a.train_r_squared), "\n");
    }
  }
  return out;
}

}  // namespace xrl::report
