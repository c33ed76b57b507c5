#include "server/pipeline_runner.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/report/report_input.h"
#include "core/rl/ppo_config.h"
#include "core/util/base64.h"
#include "server/job_runners.h"
#include "server/spec_fields.h"

namespace xrl::server {
namespace {

// One planned child job.
struct Child {
  std::string env_id;
  std::string agent;  // the agent it trains, distils or evaluates; empty for collect
  std::string kind;
  std::string id;
  JobRecord last;  // its state at the latest look
};

// A student agent: the method that distils it, the student kind and (trees) the max depth.
struct StudentPlan {
  std::string name;  // "tree-d3", "dagger-tree-d3", "logreg", "dagger-logreg", ...
  std::string method;
  std::string student;
  int max_depth = 0;
};

std::string AgentLabel(const std::string& agent, const std::string& method) {
  if (agent == "teacher") return "PPO teacher";
  const std::string prefix = method == "dagger" ? "DAgger " : method == "viper" ? "VIPER " : "";
  if (agent.ends_with("logreg")) return absl::StrCat(prefix, "logistic regression");
  return absl::StrCat(prefix, "tree d", agent.substr(agent.rfind('d') + 1));
}

std::string MethodOf(const std::string& agent) {
  if (agent == "teacher") return "";
  if (agent.starts_with("dagger-")) return "dagger";
  if (agent.starts_with("viper-")) return "viper";
  return "bc";
}

// Runs one pipeline job: a loop that submits each child once its inputs have succeeded, until
// every evaluation is done, then builds the report.
class PipelineRun {
 public:
  PipelineRun(JobManager* jobs, const ArtifactStore* artifacts,
              const report::ReportOptions& report_options, const JobRecord& job,
              JobContext& context)
      : jobs_(jobs),
        artifacts_(artifacts),
        report_options_(report_options),
        job_(job),
        context_(context),
        start_(std::chrono::steady_clock::now()) {
    for (const nlohmann::json& e : job.spec["env_ids"]) env_ids_.push_back(e);
    for (const nlohmann::json& m : job.spec["methods"]) {
      const std::string method = m;
      const std::string prefix = method == "bc" ? "" : method + "-";
      for (int d : job.spec["depths"]) {
        students_.push_back({absl::StrCat(prefix, "tree-d", d), method, "tree", d});
      }
      // Logistic regression by behaviour cloning (the paper's) and by DAgger.
      if (job.spec["logreg"].get<bool>() && method != "viper") {
        students_.push_back({prefix + "logreg", method, "logreg", 0});
      }
    }
    // After a restart: the children submitted before it, reused when their spec matches.
    for (JobRecord& j : jobs_->List()) {
      if (j.parent == job.id) previous_.push_back(std::move(j));
    }
  }

  absl::StatusOr<nlohmann::json> Run() {
    // Longest trainings first, so the short ones fill in beside them.
    std::vector<std::string> order = env_ids_;
    std::stable_sort(order.begin(), order.end(), [](const std::string& a, const std::string& b) {
      return PresetSteps(a) > PresetSteps(b);
    });
    const int planned_per_env = 3 + 2 * static_cast<int>(students_.size());
    const int planned = planned_per_env * static_cast<int>(env_ids_.size());
    int64_t seen = jobs_->ChangeCount();
    while (true) {
      if (context_.cancel.cancelled()) {
        CancelChildren();
        return absl::CancelledError("pipeline cancelled");
      }
      if (absl::Status s = Refresh(); !s.ok()) {
        CancelChildren();
        return s;
      }
      for (const std::string& env : order) {
        if (absl::Status s = Advance(env); !s.ok()) {
          CancelChildren();
          return s;
        }
      }
      int done = 0;
      for (const auto& [role, child] : children_) done += child.last.state == JobState::kSucceeded;
      // Reporting is a change too: only report news, or the wait below would wake at once.
      nlohmann::json metrics = Metrics();
      if (metrics != reported_) {
        context_.report(static_cast<double>(done) / (planned + 1), metrics);
        reported_ = std::move(metrics);
      }
      if (done == planned) break;
      seen = jobs_->WaitForAnyChange(seen, std::chrono::milliseconds(250));
      // Progress reports change jobs many times a second; look at most every 20 ms.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return Finish();
  }

 private:
  static int64_t PresetSteps(const std::string& env_id) {
    absl::StatusOr<rl::PpoConfig> c = rl::PpoPreset(env_id);
    return c.ok() ? c->total_timesteps : 0;
  }

  static std::string Role(const std::string& env, const std::string& kind,
                          const std::string& agent) {
    return absl::StrCat(env, "/", kind, agent.empty() ? "" : "/", agent);
  }

  // The child's latest state if it has SUCCEEDED.
  const JobRecord* Succeeded(const std::string& role) const {
    auto it = children_.find(role);
    if (it == children_.end() || it->second.last.state != JobState::kSucceeded) return nullptr;
    return &it->second.last;
  }

  // Submits the child for `role` unless it exists; reuses a matching child from before a restart.
  absl::Status Ensure(const std::string& env, const std::string& kind, const std::string& agent,
                      const nlohmann::json& spec) {
    const std::string role = Role(env, kind, agent);
    if (children_.contains(role)) return absl::OkStatus();
    absl::StatusOr<nlohmann::json> normalized =
        NormalizeSpec(kind, spec, [this](const std::string& id) { return jobs_->Get(id); });
    if (!normalized.ok()) {
      return absl::Status(normalized.status().code(),
                          absl::StrCat(role, ": ", normalized.status().message()));
    }
    Child child{env, agent, kind, "", {}};
    for (const JobRecord& p : previous_) {
      if (p.kind == kind && p.spec == *normalized && p.state != JobState::kFailed &&
          p.state != JobState::kCancelled) {
        child.id = p.id;
        child.last = p;
      }
    }
    if (child.id.empty()) {
      absl::StatusOr<JobRecord> submitted = jobs_->Submit(kind, *normalized, job_.id);
      if (!submitted.ok()) {
        return absl::Status(submitted.status().code(),
                            absl::StrCat(role, ": ", submitted.status().message()));
      }
      child.id = submitted->id;
      child.last = *submitted;
    }
    children_[role] = std::move(child);
    return absl::OkStatus();
  }

  // Reloads every unfinished child (a finished one does not change again); an error if one
  // failed or was cancelled by someone else.
  absl::Status Refresh() {
    for (auto& [role, child] : children_) {
      if (child.last.done()) continue;
      absl::StatusOr<JobRecord> now = jobs_->Get(child.id);
      if (!now.ok()) {
        return absl::AbortedError(absl::StrCat("child job ", child.id, " (", role,
                                               ") is gone: ", now.status().message()));
      }
      child.last = *std::move(now);
      if (child.last.state == JobState::kFailed || child.last.state == JobState::kCancelled) {
        return absl::AbortedError(absl::StrCat("child job ", child.id, " (", role, ") ",
                                               JobStateName(child.last.state), ": ",
                                               child.last.error));
      }
    }
    return absl::OkStatus();
  }

  absl::Status Advance(const std::string& env) {
    const nlohmann::json& spec = job_.spec;
    if (absl::Status s =
            Ensure(env, "train", "teacher",
                   {{"env_id", env}, {"seed", spec["seed"]}, {"timesteps", spec["timesteps"]}});
        !s.ok()) {
      return s;
    }
    const JobRecord* train = Succeeded(Role(env, "train", "teacher"));
    if (train == nullptr) return absl::OkStatus();
    if (absl::Status s =
            Ensure(env, "collect", "", {{"teacher", train->id}, {"steps", spec["steps"]}});
        !s.ok()) {
      return s;
    }
    if (absl::Status s = Ensure(env, "evaluate", "teacher",
                                {{"policy", train->id}, {"episodes", spec["episodes"]}});
        !s.ok()) {
      return s;
    }
    const JobRecord* collect = Succeeded(Role(env, "collect", ""));
    if (collect == nullptr) return absl::OkStatus();
    for (const StudentPlan& plan : students_) {
      const std::string& student = plan.name;
      nlohmann::json distill = {{"dataset", collect->id}, {"student", plan.student}};
      if (plan.method != "bc") distill["method"] = plan.method;
      if (plan.student == "tree") distill["tree"] = {{"max_depth", plan.max_depth}};
      if (absl::Status s = Ensure(env, "distill", student, distill); !s.ok()) return s;
      const JobRecord* model = Succeeded(Role(env, "distill", student));
      if (model == nullptr) continue;
      if (absl::Status s = Ensure(env, "evaluate", student,
                                  {{"policy", model->id}, {"episodes", spec["episodes"]}});
          !s.ok()) {
        return s;
      }
    }
    return absl::OkStatus();
  }

  void CancelChildren() {
    for (auto& [role, child] : children_) {
      if (!child.last.done()) (void)jobs_->Cancel(child.id);
    }
  }

  // The agent's result once its evaluation has succeeded.
  std::optional<report::AgentResult> Agent(const std::string& env, const std::string& agent) const {
    const JobRecord* eval = Succeeded(Role(env, "evaluate", agent));
    const JobRecord* model =
        Succeeded(agent == "teacher" ? Role(env, "train", agent) : Role(env, "distill", agent));
    if (eval == nullptr || model == nullptr) return std::nullopt;
    report::AgentResult a;
    a.name = agent;
    a.method = MethodOf(agent);
    a.label = AgentLabel(agent, a.method);
    a.model_job = model->id;
    a.evaluate_job = eval->id;
    const nlohmann::json& r = eval->result;
    a.episodes = r.value("episodes", 0);
    a.mean_return = r.value("mean_return", 0.0);
    a.std_return = r.value("std_return", 0.0);
    a.min_return = r.value("min_return", 0.0);
    a.max_return = r.value("max_return", 0.0);
    if (r.contains("fidelity")) a.fidelity = r["fidelity"].get<double>();
    const nlohmann::json& m = model->result;
    if (agent == "teacher") {
      a.fit_seconds = m.value("wall_seconds", 0.0);
    } else {
      a.fit_seconds = m.value("fit_seconds", 0.0);
      a.train_accuracy = m.value("train_accuracy", 0.0);
      a.n_leaves = m.value("n_leaves", 0);
      a.depth = m.value("depth", 0);
      if (model->spec["student"] == "tree") a.max_depth = model->spec["tree"]["max_depth"];
    }
    return a;
  }

  std::vector<std::string> Agents() const {
    std::vector<std::string> agents = {"teacher"};
    for (const StudentPlan& p : students_) agents.push_back(p.name);
    return agents;
  }

  nlohmann::json Children() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [role, child] : children_) {
      out.push_back({{"id", child.id},
                     {"role", role},
                     {"kind", child.kind},
                     {"state", JobStateName(child.last.state)}});
    }
    return out;
  }

  nlohmann::json Metrics() const {
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& env : env_ids_) {
      for (const std::string& agent : Agents()) {
        if (std::optional<report::AgentResult> a = Agent(env, agent)) {
          nlohmann::json row = report::ToJson(*a);
          row["env_id"] = env;
          rows.push_back(std::move(row));
        }
      }
    }
    return {{"children", Children()}, {"rows", rows}};
  }

  absl::StatusOr<nlohmann::json> Finish() {
    report::ReportInput input;
    input.command = job_.spec["command"];
    if (input.command.empty()) input.command = absl::StrCat("pipeline job ", job_.id);
    input.seed = job_.spec["seed"];
    for (const std::string& env : env_ids_) {
      report::EnvResults e;
      e.env_id = env;
      e.teacher_timesteps = Succeeded(Role(env, "train", "teacher"))->result.value("timesteps", 0);
      e.dataset_rows = Succeeded(Role(env, "collect", ""))->result.value("rows", 0);
      for (const std::string& agent : Agents()) {
        e.agents.push_back(*Agent(env, agent));
        const JobRecord* model = Succeeded(Role(env, "distill", agent));
        if (model == nullptr) continue;
        if (agent == "logreg") {
          absl::StatusOr<nlohmann::json> saved = artifacts_->Read(model->id);
          if (!saved.ok()) return saved.status();
          e.logreg = *std::move(saved);
        } else if (model->result.contains("rules")) {
          e.tree_rules[agent] = model->result["rules"];
        }
      }
      input.envs.push_back(std::move(e));
    }
    input.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    absl::StatusOr<std::vector<report::ReportFile>> files =
        report::BuildReport(input, report_options_);
    if (!files.ok()) return files.status();
    nlohmann::json bundle = {
        {"format", "xrl.report_bundle"}, {"version", 1}, {"files", nlohmann::json::array()}};
    nlohmann::json paths = nlohmann::json::array();
    for (const report::ReportFile& f : *files) {
      bundle["files"].push_back({{"path", f.path}, {"base64", util::Base64Encode(f.content)}});
      paths.push_back(f.path);
    }
    if (absl::Status s = artifacts_->Write(job_.id, bundle); !s.ok()) return s;
    // The job keeps the figures; the trees and weights are in the report (results.json).
    nlohmann::json results = report::ToJson(input);
    for (nlohmann::json& e : results["envs"]) {
      e.erase("tree_rules");
      e.erase("logreg");
    }
    return nlohmann::json{{"report", job_.id},
                          {"files", paths},
                          {"results", results},
                          {"wall_seconds", input.wall_seconds},
                          {"children", Children()}};
  }

  JobManager* const jobs_;
  const ArtifactStore* const artifacts_;
  const report::ReportOptions& report_options_;
  const JobRecord& job_;
  JobContext& context_;
  const std::chrono::steady_clock::time_point start_;
  std::vector<std::string> env_ids_;
  std::vector<StudentPlan> students_;
  std::vector<JobRecord> previous_;
  std::map<std::string, Child> children_;  // by role "<env>/<kind>[/<agent>]"
  nlohmann::json reported_;                // the metrics last reported
};

}  // namespace

absl::StatusOr<nlohmann::json> NormalizePipelineSpec(const nlohmann::json& spec) {
  nlohmann::json out = spec.is_null() ? nlohmann::json::object() : spec;
  if (absl::Status s = AllowOnly(out, {"env_ids", "seed", "timesteps", "steps", "episodes",
                                       "depths", "logreg", "methods", "command"});
      !s.ok()) {
    return s;
  }
  if (!out.contains("env_ids") || !out["env_ids"].is_array() || out["env_ids"].empty()) {
    return FieldError("env_ids", "required: a non-empty list of environment ids");
  }
  std::set<std::string> seen;
  for (const nlohmann::json& e : out["env_ids"]) {
    if (!e.is_string()) return FieldError("env_ids", "every entry must be a string");
    if (absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(e.get<std::string>());
        !found.ok()) {
      return FieldError("env_ids", std::string(found.status().message()));
    }
    if (!seen.insert(e.get<std::string>()).second) {
      return FieldError("env_ids", absl::StrCat("'", e.get<std::string>(), "' is listed twice"));
    }
  }
  struct Int {
    const char* field;
    int64_t fallback, lo, hi;
  };
  for (const Int& f : {Int{"seed", 0, 0, INT64_MAX}, Int{"timesteps", 0, 0, 1000000000},
                       Int{"steps", 10000, 1, 10000000}, Int{"episodes", 100, 1, 100000}}) {
    absl::StatusOr<int64_t> v = IntField(out, f.field, f.fallback, f.lo, f.hi);
    if (!v.ok()) return v.status();
    out[f.field] = *v;
  }
  if (!out.contains("depths")) out["depths"] = {1, 2, 3, 4};
  if (!out["depths"].is_array()) return FieldError("depths", "must be a list of integers 1..20");
  std::set<int64_t> depths;
  for (const nlohmann::json& d : out["depths"]) {
    if (!d.is_number_integer() || d.get<int64_t>() < 1 || d.get<int64_t>() > 20 ||
        !depths.insert(d.get<int64_t>()).second) {
      return FieldError("depths", "must be a list of distinct integers 1..20");
    }
  }
  if (!out.contains("methods")) out["methods"] = {"bc"};
  std::set<std::string> methods;
  if (!out["methods"].is_array() || out["methods"].empty()) {
    return FieldError("methods", "must be a non-empty list of 'bc', 'dagger', 'viper'");
  }
  for (const nlohmann::json& m : out["methods"]) {
    if (!m.is_string() || (m != "bc" && m != "dagger" && m != "viper") ||
        !methods.insert(m.get<std::string>()).second) {
      return FieldError("methods", "must be a list of distinct 'bc', 'dagger', 'viper'");
    }
  }
  if (!out.contains("logreg")) out["logreg"] = true;
  if (!out["logreg"].is_boolean()) return FieldError("logreg", "must be true or false");
  const bool logreg_student =
      out["logreg"].get<bool>() && (methods.contains("bc") || methods.contains("dagger"));
  if (depths.empty() && !logreg_student) {
    return FieldError("depths",
                      "empty, and no logistic regression (logreg false, or only "
                      "viper): there would be no student");
  }
  if (!out.contains("command")) out["command"] = "";
  if (!out["command"].is_string() || out["command"].get<std::string>().size() > 1000) {
    return FieldError("command", "must be a string of at most 1000 characters");
  }
  return out;
}

JobRunner MakePipelineRunner(JobManager* jobs, const ArtifactStore* artifacts,
                             report::ReportOptions report_options) {
  return [jobs, artifacts, report_options](const JobRecord& job,
                                           JobContext& context) -> absl::StatusOr<nlohmann::json> {
    return PipelineRun(jobs, artifacts, report_options, job, context).Run();
  };
}

}  // namespace xrl::server
