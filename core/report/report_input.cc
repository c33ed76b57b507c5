#include "core/report/report_input.h"

#include "absl/strings/str_cat.h"
#include "core/util/shortest_double.h"

namespace xrl::report {
namespace {

nlohmann::json Optional(const std::optional<double>& v) {
  return v.has_value() ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::optional<double> OptionalFrom(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  return j[key].get<double>();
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
  return {{"name", a.name},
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
}

nlohmann::json ToJson(const EnvResults& e) {
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentResult& a : e.agents) agents.push_back(ToJson(a));
  nlohmann::json trees = nlohmann::json::object();
  for (const auto& [name, rules] : e.tree_rules) trees[name] = rules;
  return {{"env_id", e.env_id},
          {"teacher_timesteps", e.teacher_timesteps},
          {"dataset_rows", e.dataset_rows},
          {"agents", agents},
          {"tree_rules", trees},
          {"logreg", e.logreg}};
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

absl::StatusOr<ReportInput> ReportInputFromJson(const nlohmann::json& j) {
  ReportInput r;
  try {
    if (j.at("format") != "xrl.pipeline_results") {
      return absl::InvalidArgumentError("format: expected 'xrl.pipeline_results'");
    }
    r.title = j.at("title").get<std::string>();
    r.command = j.at("command").get<std::string>();
    r.seed = j.at("seed").get<uint64_t>();
    r.wall_seconds = j.at("wall_seconds").get<double>();
    for (const nlohmann::json& je : j.at("envs")) {
      EnvResults e;
      e.env_id = je.at("env_id").get<std::string>();
      e.teacher_timesteps = je.at("teacher_timesteps").get<int64_t>();
      e.dataset_rows = je.at("dataset_rows").get<int64_t>();
      for (const nlohmann::json& ja : je.at("agents")) {
        AgentResult a;
        a.name = ja.at("name").get<std::string>();
        a.label = ja.at("label").get<std::string>();
        a.method = ja.value("method", "");
        a.model_job = ja.at("model_job").get<std::string>();
        a.evaluate_job = ja.at("evaluate_job").get<std::string>();
        a.episodes = ja.at("episodes").get<int>();
        a.mean_return = ja.at("mean_return").get<double>();
        a.std_return = ja.at("std_return").get<double>();
        a.min_return = ja.at("min_return").get<double>();
        a.max_return = ja.at("max_return").get<double>();
        a.fidelity = OptionalFrom(ja, "fidelity");
        a.train_accuracy = OptionalFrom(ja, "train_accuracy");
        a.n_leaves = ja.at("n_leaves").get<int>();
        a.depth = ja.at("depth").get<int>();
        a.max_depth = ja.at("max_depth").get<int>();
        a.fit_seconds = ja.at("fit_seconds").get<double>();
        e.agents.push_back(std::move(a));
      }
      for (const auto& [name, rules] : je.at("tree_rules").items()) e.tree_rules[name] = rules;
      e.logreg = je.at("logreg");
      r.envs.push_back(std::move(e));
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("pipeline results: ", e.what()));
  }
  return r;
}

std::string ResultsCsv(const ReportInput& r) {
  std::string out =
      "env_id,agent,label,method,episodes,mean_return,std_return,min_return,max_return,fidelity,"
      "train_accuracy,n_leaves,depth,fit_seconds,model_job,evaluate_job\n";
  for (const EnvResults& e : r.envs) {
    for (const AgentResult& a : e.agents) {
      absl::StrAppend(&out, e.env_id, ",", a.name, ",\"", a.label, "\",", a.method, ",", a.episodes,
                      ",", util::ShortestDouble(a.mean_return), ",",
                      util::ShortestDouble(a.std_return), ",", util::ShortestDouble(a.min_return),
                      ",", util::ShortestDouble(a.max_return), ",", Cell(a.fidelity), ",",
                      Cell(a.train_accuracy), ",", a.n_leaves > 0 ? std::to_string(a.n_leaves) : "",
                      ",", a.n_leaves > 0 ? std::to_string(a.depth) : "", ",",
                      util::ShortestDouble(a.fit_seconds), ",", a.model_job, ",", a.evaluate_job,
                      "\n");
    }
  }
  return out;
}

}  // namespace xrl::report
