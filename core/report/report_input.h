// What a pipeline report shows: per environment, the evaluation of the teacher and of each
// student, and the students themselves (tree rules, logistic-regression weights).
#ifndef XRL_CORE_REPORT_REPORT_INPUT_H_
#define XRL_CORE_REPORT_REPORT_INPUT_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/report/policy_map.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "core/students/tree.h"

namespace xrl::report {

// One agent's evaluation (returns in the environment's reward units, over `episodes` episodes).
struct AgentResult {
  // "teacher", "tree-d<k>" and "logreg" (behaviour cloning), "dagger-tree-d<k>",
  // "viper-tree-d<k>", "dagger-logreg".
  std::string name;
  std::string label;   // for people: "PPO teacher", "tree d3", "DAgger tree d3", ...
  std::string method;  // students: "bc", "dagger" or "viper"; empty for the teacher
  std::string model_job;
  std::string evaluate_job;
  int episodes = 0;
  double mean_return = 0.0;
  double std_return = 0.0;  // population standard deviation over the episodes
  double min_return = 0.0;
  double max_return = 0.0;
  // Students of discrete-action environments: fraction of the states the student visits on which
  // it picks the teacher's action.
  std::optional<double> fidelity;
  // Students of continuous-action environments instead (EvaluateResult's definitions): on the
  // states the student visits, the mean |student action - teacher action| in the action's units
  // and the R^2 of the student's actions as predictions of the teacher's.
  std::optional<double> action_mae;
  std::optional<double> action_r_squared;
  // The same on the training dataset (DistillResult.train_mae / train_r_squared).
  std::optional<double> train_mae;
  std::optional<double> train_r_squared;
  // Return-tuned trees: the mean return over the tuning's search episodes (the gap to mean_return,
  // measured on the evaluation seeds, is the search set's overfit).
  std::optional<double> search_return;
  // Students of discrete-action environments: agreement with the teacher's labels on the
  // training dataset.
  std::optional<double> train_accuracy;
  int n_leaves = 0;  // trees only
  int depth = 0;     // trees only: the fitted depth (<= max depth)
  int max_depth = 0;
  // Teacher: PPO training wall time; students: fit time. Seconds.
  double fit_seconds = 0.0;
};

struct EnvResults {
  std::string env_id;
  int64_t teacher_timesteps = 0;  // 0 for a teacher the pipeline did not train
  // Empty when the pipeline trained the teacher; else how it was given (a sentence fragment shown
  // after "Teacher: ", e.g. "imported (ONNX) as job j..., given to this pipeline").
  std::string teacher_source;
  int64_t dataset_rows = 0;
  std::vector<AgentResult> agents;  // teacher first, then students in the pipeline's order
  // Agent name -> that agent's fitted tree (every tree student of the environment).
  std::map<std::string, students::DecisionTree> trees;
  // Return-tuned tree agents ("tune-tree-d<k>") -> the tree each started from: the
  // behaviour-cloning tree, unless tune_start_kinds names another start.
  std::map<std::string, students::DecisionTree> tune_starts;
  // Return-tuned tree agents -> the winning start (TuneFigures.start, a tune::StartKindName such
  // as "exhaustive_grid": the exhaustive depth-2 grid search's best tree). Absent or "imitation":
  // the behaviour-cloning tree. Any other name is shown as it is.
  std::map<std::string, std::string> tune_start_kinds;
  // Return-tuned tree agents -> the winning start's mean return over the tuning's search set,
  // before tuning (TuneFigures.start_search_return); absent when the job result had no figures.
  std::map<std::string, double> tune_start_search_returns;
  // The behaviour-cloning logistic regression ("logreg"), when the pipeline fitted one.
  std::optional<students::LogisticRegression> logreg;
  // Continuous-action environments: agent name -> its regression tree (in place of `trees`), and
  // the behaviour-cloning linear student ("linear"), when the pipeline fitted one.
  std::map<std::string, students::RegressionTree> regression_trees;
  std::optional<students::LinearStudent> linear;
  // Environments with a policy map (HasPolicyMap): per tree method ("bc", "dagger", ...) the map
  // of the teacher and that method's trees, teacher first, trees by max depth. Not exported to
  // results.json (the report draws it).
  std::map<std::string, PolicyMap> policy_maps;

  const AgentResult* Find(const std::string& name) const;
};

struct ReportInput {
  std::string title = "Explainable RL through behavioural cloning";
  std::string command;  // the command line that produced the results, shown in the report
  uint64_t seed = 0;
  double wall_seconds = 0.0;  // the whole pipeline
  std::vector<EnvResults> envs;
};

nlohmann::json ToJson(const AgentResult& a);
// "tree_rules" holds explain::TreeRulesJson of each tree, "logreg" LogisticRegression::ToJson
// (null without one), "tune_start_rules" (only when there are tuned trees) the starts' rules and
// "tune_start" (likewise) per tuned tree {"kind": its winning start, "imitation" unless
// tune_start_kinds names another, "start_search_return": number or null};
// continuous-action environments also "regression_tree_rules" (explain::TreeRulesJson)
// and "linear" (LinearStudent::ToJson or null).
// Precondition: every tree is of a registered environment (PlanReport checks this and the trees'
// shape before it exports them).
nlohmann::json ToJson(const EnvResults& e);
// The report's results.json.
nlohmann::json ToJson(const ReportInput& r);

// results.csv: one row per (environment, agent), RFC 4180, header first; the continuous
// students' action_mae, action_r_squared, train_mae, train_r_squared are the last columns (empty
// for other agents).
std::string ResultsCsv(const ReportInput& r);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_INPUT_H_
