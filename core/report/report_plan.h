// PLAN, the first stage of BuildReport: from the pipeline's results, decide every figure (what it
// shows, its caption, its file paths, the gnuplot script or DOT source it is drawn from) and every
// file known before rendering. Pure: no files, no processes; testable without gnuplot or dot.
#ifndef XRL_CORE_REPORT_REPORT_PLAN_H_
#define XRL_CORE_REPORT_REPORT_PLAN_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/report/agent_selection.h"
#include "core/report/report_file.h"
#include "core/report/report_input.h"

namespace xrl::report {

enum class FigureKind {
  kReturns,        // chart: every paper agent's mean return against the solved threshold
  kImportances,    // chart: feature importances of the behaviour-cloning depth-3 tree
  kTree,           // tree: the behaviour-cloning depth-3 tree ("tree-d3")
  kSmallestTree,   // tree: the smallest tree that solves the task, when it is not "tree-d3"
  kFrontier,       // chart: return against max depth per method
  kLogRegWeights,  // chart: the logistic regression's weights
  kTuneStart,      // tree: a return-tuned tree's behaviour-cloning start (EnvResults::tune_starts)
  kTunedTree,      // tree: that return-tuned tree, shown beside its start
  kPolicyMap,      // chart: the teacher's and one method's trees' actions over the state space
};

// A picture shown in the page: `base`.svg (inline in index.html) and `base`.png. Two figures may
// show the same picture (a tuned tree that is also the smallest solving tree); its files are
// listed and drawn once.
struct PlannedFigure {
  FigureKind kind = FigureKind::kReturns;
  std::string id;       // DOM id of its <img>: "fig-cartpole-v1-returns"
  std::string base;     // "figures/cartpole-v1-returns"
  std::string source;   // what it is drawn from: `base`.gp for charts, the tree's DOT file
  std::string caption;  // HTML
  std::string script;   // charts: the gnuplot script (the content of `source`); trees: empty

  bool drawn_by_dot() const {
    return kind == FigureKind::kTree || kind == FigureKind::kSmallestTree ||
           kind == FigureKind::kTuneStart || kind == FigureKind::kTunedTree;
  }
};

// One tree (a tree student, or a return-tuned tree's start): its rules files and its picture
// (`base`.svg always; `base`.png only when a figure shows it).
struct PlannedTree {
  // AgentResult::name ("tree-d3"); a tuned tree's start: the tuned agent's name + "-start"
  // ("tune-tree-d2-start", so its files are "rules/cartpole-v1-tune-tree-d2-start.json", ...).
  std::string agent;
  std::string label;  // AgentResult::label; a start: "start of tuned tree d2 (behaviour cloning)"
  int leaves = 0;
  std::string base;       // "figures/cartpole-v1-tree-d3"
  ReportFile dot;         // `base`.dot: explain::TreeDot
  ReportFile rules_json;  // "rules/cartpole-v1-tree-d3.json": explain::TreeRulesJson, indent 2
  ReportFile rules_text;  // "rules/cartpole-v1-tree-d3.txt": explain::TreeRulesText, 4 decimals
};

// The logistic regression's weights as the page shows them (chart and table); for a
// continuous-action environment the linear student's coefficients (one row per action component,
// the intercept as the last column).
struct LogRegWeights {
  bool standardized = false;
  std::string row_header = "logit";          // the table's first column: "logit" or "action"
  std::vector<std::string> logits;           // one name per row: an action, or "log-odds of ..."
  std::vector<std::string> features;         // the environment's observation names
  std::vector<std::vector<double>> weights;  // [logit][feature], as the model applies them
  // What the chart shows: each weight times its feature's training standard deviation (the
  // change of the logit per standard deviation of the feature), so features of different scales
  // compare; equal to `weights` for a model fitted on standardised features. Empty for the
  // linear student, whose chart shows its raw coefficients.
  std::vector<std::vector<double>> per_std;  // [logit][feature]
};

// One return-tuned tree in the "Return tuning" table. Returns in the environment's reward units.
struct TuningRow {
  std::string agent;  // "tune-tree-d2"
  std::string label;  // "tuned tree d2"
  int max_depth = 0;
  // The winning start for people (from EnvResults::tune_start_kinds): "bc tree" for the
  // imitation start, "exhaustive grid", or an unknown start's raw name. Plain text.
  std::string start;
  // The winning start's mean return on the search set, before tuning
  // (EnvResults::tune_start_search_returns); nullopt when not recorded.
  std::optional<double> start_search_return;
  std::optional<double> search_return;  // AgentResult::search_return: on the search set
  double evaluation_return = 0.0;       // AgentResult::mean_return: on the evaluation seeds
  // search_return - evaluation_return (the search set's overfit); nullopt without a search return.
  std::optional<double> gap;
  // The mean return of the behaviour-cloning tree of the same max depth ("tree-d<k>") on the
  // evaluation seeds, whichever start won; nullopt when the pipeline fitted none.
  std::optional<double> bc_evaluation_return;
};

// The "Return tuning" table of an environment with return-tuned trees.
struct TuningTable {
  std::string caption;          // HTML: which seeds each column's return is on
  std::vector<TuningRow> rows;  // by max depth
};

struct EnvPlan {
  std::string env_id;
  std::string slug;  // EnvSlug(env_id)
  double reward_threshold = 0.0;
  // False for Pendulum-v1 (Gymnasium registers it without a threshold): nothing is "solved".
  bool has_reward_threshold = true;
  // Continuous actions: students are compared with the teacher by action MAE and R^2, not
  // agreement rates.
  bool continuous = false;
  EpisodeRange episodes;  // over every agent of the environment
  // In page order. Invariant: the kTuneStart and kTunedTree figures come last, each kTuneStart
  // directly followed by the kTunedTree of its tuned tree.
  std::vector<PlannedFigure> figures;
  std::vector<PlannedTree> trees;  // in agent order; a tuned tree's start just before it
  std::optional<LogRegWeights> logreg;
  std::optional<TuningTable> tuning;  // when the environment has return-tuned trees
};

struct ReportPlan {
  std::string command;  // the command shown with every figure (input.command or a default)
  EpisodeRange summary_episodes;  // over the paper agents of every environment
  // Invariant: envs[i] is the plan of input.envs[i].
  std::vector<EnvPlan> envs;
  ReportFile results_json;  // "results.json": ToJson(input), indent 2
  ReportFile results_csv;   // "results.csv": ResultsCsv(input)
};

// The plan of `input`'s report. InvalidArgumentError for an unknown environment, a tree (tuned
// trees' starts included) or logistic regression that is malformed or of another environment, an
// agent name that is not a plain file-name part ([A-Za-z0-9._-], not starting with '.'), or two
// files with the same path (e.g. an environment listed twice). Never throws. Thread-safe.
absl::StatusOr<ReportPlan> PlanReport(const ReportInput& input);

// The files known before rendering, in report order: per environment its gnuplot scripts, then
// per tree its DOT file and rules (JSON, text).
std::vector<ReportFile> SourceFiles(const ReportPlan& plan);

// Every path the finished report will have, index.html first (sources, pictures, results).
std::vector<std::string> ReportPaths(const ReportPlan& plan);

// "CartPole-v1" -> "cartpole-v1": the prefix of an environment's report files.
std::string EnvSlug(const std::string& env_id);

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_REPORT_PLAN_H_
