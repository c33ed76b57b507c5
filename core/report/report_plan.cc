#include "core/report/report_plan.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/explain/tree_export.h"
#include "core/report/charts.h"
#include "core/report/format.h"
#include "core/report/html.h"
#include "core/report/paper_reference.h"
#include "core/tune/best_start.h"
#include "core/util/shortest_double.h"

namespace xrl::report {
namespace {

constexpr char kTeacherColor[] = "#4c72b0";
constexpr char kTreeColor[] = "#55a868";
constexpr char kLogRegColor[] = "#dd8452";

std::string Color(const AgentResult& a) {
  if (a.name == "teacher") return kTeacherColor;
  if (a.name == "logreg" || a.name == "linear") return kLogRegColor;
  return kTreeColor;
}

// " (the paper's Figure 3)", or "" when the paper does not cover the environment.
std::string PaperRef(const std::string& env_id, PaperFigure figure) {
  const std::optional<int> number = PaperFigureNumber(env_id, figure);
  return number.has_value() ? absl::StrCat(" (the paper's Figure ", *number, ")") : "";
}

// nlohmann's dump throws on strings that are not UTF-8 (a label, a command line); the report
// turns that into a Status.
absl::StatusOr<std::string> Dump(const nlohmann::json& j, const std::string& what) {
  try {
    return j.dump(2);
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": ", e.what()));
  }
}

// A name that is safe as part of a file name: [A-Za-z0-9._-]+, not starting with '.'.
bool IsPlainName(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') {
      return false;
    }
  }
  return true;
}

// The tree exports index feature and action names by the nodes' fields, so a tree must be
// well-formed and of `env_id` before any export sees it. Either action kind's tree.
template <rl::ActionSpace Space>
absl::Status CheckTree(const std::string& env_id, const std::string& name,
                       const students::Tree<Space>& tree) {
  const std::string where = absl::StrCat(env_id, " ", name, ": ");
  if (!IsPlainName(name)) {
    return absl::InvalidArgumentError(absl::StrCat(where, "not a plain file-name part"));
  }
  if (tree.env_id() != env_id) {
    return absl::InvalidArgumentError(absl::StrCat(where, "a tree of ", tree.env_id()));
  }
  // Tree::FromJson is the one home of the structural rules (dimensions, child indices, value
  // sizes); a tree that it refuses is malformed.
  absl::StatusOr<students::Tree<Space>> checked = students::Tree<Space>::FromJson(tree.ToJson());
  if (!checked.ok())
    return absl::InvalidArgumentError(absl::StrCat(where, checked.status().message()));
  if constexpr (!Space::kContinuous) {  // the majority action of every node names an action
    for (const students::TreeNode& n : tree.nodes()) {
      if (n.action < 0 || n.action >= tree.num_actions()) {
        return absl::InvalidArgumentError(absl::StrCat(where, "a node's action is out of range"));
      }
    }
  }
  return absl::OkStatus();
}

// A chart figure: the script draws `base`.svg and `base`.png and is saved as `base`.gp.
template <typename Chart>
PlannedFigure ChartFigure(FigureKind kind, std::string id, const std::string& base,
                          std::string caption, const Chart& chart) {
  return {kind,         std::move(id),      base,
          base + ".gp", std::move(caption), GnuplotScript(chart, base + ".svg", base + ".png")};
}

// Mean return of every paper agent against the solved threshold.
PlannedFigure ReturnsFigure(const EnvResults& e, const envs::EnvSpec& spec,
                            const std::string& slug) {
  const std::vector<const AgentResult*> agents = PaperAgents(e);
  const std::string episodes = EpisodesText(EpisodesOf(agents));
  BarChart chart;
  chart.title = absl::StrCat(e.env_id, ": mean return over ", episodes);
  chart.y_label = "return (mean, error bar = std)";
  for (const AgentResult* a : agents) {
    chart.categories.push_back(a->label);
    chart.values.push_back(a->mean_return);
    chart.errors.push_back(a->std_return);
    chart.colors.push_back(Color(*a));
  }
  if (spec.has_reward_threshold) {
    chart.reference = spec.reward_threshold;
    chart.reference_label = absl::StrCat("solved: ", util::ShortestDouble(spec.reward_threshold));
  }
  return ChartFigure(FigureKind::kReturns, absl::StrCat("fig-", slug, "-returns"),
                     absl::StrCat("figures/", slug, "-returns"),
                     absl::StrCat("Mean return of the teacher and each student over ", episodes,
                                  ", error bars one standard deviation",
                                  spec.has_reward_threshold ? ", dashed line the solved threshold"
                                                            : " (the task has no solved threshold)",
                                  PaperRef(e.env_id, PaperFigure::kReturns), "."),
                     chart);
}

// Feature importances of the behaviour-cloning depth-3 tree.
PlannedFigure ImportancesFigure(const std::string& env_id, const envs::EnvSpec& spec,
                                const std::string& slug, std::vector<double> importances) {
  BarChart chart;
  chart.title = absl::StrCat(env_id, ": feature importances of the depth-3 tree");
  chart.y_label = "importance (impurity decrease, sums to 1)";
  chart.categories = spec.observation_names;
  chart.values = std::move(importances);
  chart.colors.assign(chart.values.size(), kTreeColor);
  return ChartFigure(FigureKind::kImportances, absl::StrCat("fig-", slug, "-importances"),
                     absl::StrCat("figures/", slug, "-importances-d3"),
                     absl::StrCat("Feature importances of the depth-3 tree (normalised total "
                                  "impurity decrease per feature)",
                                  PaperRef(env_id, PaperFigure::kImportances), "."),
                     chart);
}

PlannedFigure TreeFigure(FigureKind kind, std::string id, const PlannedTree& tree,
                         std::string caption) {
  return {kind, std::move(id), tree.base, tree.dot.path, std::move(caption), ""};
}

// A tree's rules files and DOT source, named after `name` (a regression tree's leaves read
// "Torque = 1.73"). Precondition: CheckTree passed.
template <rl::ActionSpace Space>
absl::StatusOr<PlannedTree> PlanTree(const std::string& slug, const std::string& name,
                                     const std::string& label, const students::Tree<Space>& tree) {
  PlannedTree t;
  t.agent = name;
  t.label = label;
  t.leaves = tree.num_leaves();
  t.base = absl::StrCat("figures/", slug, "-", name);
  t.dot = {t.base + ".dot", explain::TreeDot(tree)};
  const std::string rules = absl::StrCat("rules/", slug, "-", name);
  absl::StatusOr<std::string> json = Dump(explain::TreeRulesJson(tree), rules + ".json");
  if (!json.ok()) return json.status();
  t.rules_json = {rules + ".json", *std::move(json)};
  t.rules_text = {rules + ".txt", explain::TreeRulesText(tree, 4, /*action_names=*/true)};
  return t;
}

// The caption of the behaviour-cloning depth-3 tree's figure.
std::string DepthThreeCaption(const std::string& env_id, bool regression) {
  return regression
             ? "The depth-3 regression tree: each box a test on one feature (True to the left) or "
               "a leaf with its action value, coloured from the lowest leaf value (white) to the "
               "highest (orange)."
             : absl::StrCat(
                   "The depth-3 tree: each box a test on one feature (True to the left) "
                   "or a leaf with its action, coloured by majority action",
                   PaperRef(env_id, PaperFigure::kTree), ".");
}

// One policy-map figure per method of e.policy_maps.
void PlanPolicyMaps(const EnvResults& e, EnvPlan* plan) {
  for (const auto& [method, map] : e.policy_maps) {
    const std::string base = absl::StrCat("figures/", plan->slug, "-policy-map-", method);
    const bool pendulum = e.env_id == "Pendulum-v1";
    std::string caption = absl::StrCat(
        "Policy map (", HtmlEscape(MethodName(method)),
        "): the action of the teacher and of each tree at the centre of every cell of a ", map.nx,
        " &times; ", map.ny, " grid over ",
        pendulum ? "(angle, angular velocity), the angle's cosine and sine making the observation"
                 : HtmlEscape(absl::StrCat("(", map.x_name, ", ", map.y_name, ")")),
        map.action_names.empty() ? absl::StrCat(", coloured by ", HtmlEscape(map.action_name),
                                                " (blue lowest, white "
                                                "the middle of the action range, red highest)")
                                 : ", one colour per action",
        ". Solid black: the tree's split lines",
        pendulum ? " (drawn where neighbouring cells reach different leaves: a test on the "
                   "angle's cosine or sine is a pair of vertical lines in this view)"
                 : "",
        "; dashed: ",
        map.episodes == 0
            ? std::string("no trajectories")
            : absl::StrCat(
                  "each agent's evaluation episode", map.episodes == 1 ? "" : "s", " from seed ",
                  map.seed,
                  map.episodes == 1 ? "" : absl::StrCat(" to ", map.seed + map.episodes - 1)),
        ".");
    plan->figures.push_back(
        {FigureKind::kPolicyMap, absl::StrCat("fig-", plan->slug, "-policy-map-", method), base,
         base + ".gp", std::move(caption),
         GnuplotScript(map, absl::StrCat(e.env_id, ": policy map, ", MethodName(method)),
                       base + ".svg", base + ".png")});
  }
}

// Every tree agent's files (`trees`: e.trees or e.regression_trees) and, in agent order, the
// tree figures: the behaviour-cloning depth-3 tree (with its importances first, the paper's
// order) and the smallest solving tree (none for a task without a solved threshold).
template <rl::ActionSpace Space>
absl::Status PlanTrees(const EnvResults& e, const envs::EnvSpec& spec,
                       const std::map<std::string, students::Tree<Space>>& trees, EnvPlan* plan) {
  const AgentResult* smallest =
      spec.has_reward_threshold ? SmallestSolving(e, spec.reward_threshold) : nullptr;
  const std::string& slug = plan->slug;
  for (const AgentResult& agent : e.agents) {
    auto found = trees.find(agent.name);
    if (found == trees.end()) continue;
    absl::StatusOr<PlannedTree> tree = PlanTree(slug, agent.name, agent.label, found->second);
    if (!tree.ok()) return tree.status();
    // Invariant: a tree figure's source is the DOT file of a tree in plan->trees, which
    // RenderFigures draws as SVG for every tree and as PNG for figures.
    if (agent.name == "tree-d3") {
      plan->figures.push_back(
          ImportancesFigure(e.env_id, spec, slug, found->second.FeatureImportances()));
      plan->figures.push_back(TreeFigure(FigureKind::kTree, absl::StrCat("fig-", slug, "-tree-d3"),
                                         *tree, DepthThreeCaption(e.env_id, Space::kContinuous)));
    } else if (&agent == smallest) {
      plan->figures.push_back(
          TreeFigure(FigureKind::kSmallestTree, absl::StrCat("fig-", slug, "-smallest"), *tree,
                     absl::StrCat("The smallest tree that solves ", HtmlEscape(e.env_id), ": ",
                                  HtmlEscape(agent.label), ", ", tree->leaves,
                                  " leaves, mean return ", Fixed(agent.mean_return, 1), ".")));
    }
    plan->trees.push_back(*std::move(tree));
  }
  return absl::OkStatus();
}

// Return against depth per method, drawn when there is more to see than the paper's bars: more
// than one method, or depths beyond 4.
std::optional<PlannedFigure> FrontierFigure(const EnvResults& e, std::optional<double> threshold,
                                            const std::string& slug) {
  const std::vector<std::string> methods = TreeMethods(e);
  std::vector<const AgentResult*> trees;
  int max_depth = 0;
  for (const std::string& m : methods) {
    for (const AgentResult* a : TreesOf(e, m)) {
      trees.push_back(a);
      max_depth = std::max(max_depth, a->max_depth);
    }
  }
  if (methods.size() < 2 && max_depth <= 4) return std::nullopt;
  const EpisodeRange episodes = EpisodesOf(trees);
  LineChart chart;
  chart.title = absl::StrCat(e.env_id, ": return against tree depth");
  chart.x_label = "max depth";
  chart.y_label = episodes.uniform() ? absl::StrCat("mean return (", episodes.most, " episodes)")
                                     : absl::StrCat("mean return (", episodes.fewest, " to ",
                                                    episodes.most, " episodes)");
  for (const std::string& m : methods) {
    chart.series.push_back(MethodName(m));
    chart.x.emplace_back();
    chart.y.emplace_back();
    for (const AgentResult* a : TreesOf(e, m)) {
      chart.x.back().push_back(a->max_depth);
      chart.y.back().push_back(a->mean_return);
    }
  }
  if (const AgentResult* teacher = e.Find("teacher")) {
    chart.references.push_back(teacher->mean_return);
    chart.reference_labels.push_back(absl::StrCat("teacher: ", Fixed(teacher->mean_return, 1)));
  }
  if (threshold.has_value()) {
    chart.references.push_back(*threshold);
    chart.reference_labels.push_back(absl::StrCat("solved: ", util::ShortestDouble(*threshold)));
  }
  return ChartFigure(FigureKind::kFrontier, absl::StrCat("fig-", slug, "-frontier"),
                     absl::StrCat("figures/", slug, "-frontier"),
                     absl::StrCat("Mean return over ", EpisodesText(episodes),
                                  " against the trees' max depth, per method; dashed: the teacher",
                                  threshold.has_value() ? " and the solved threshold." : "."),
                     chart);
}

// The winning start of tuned tree `agent` as a tune::StartKindName; "imitation" when none is
// recorded (EnvResults::tune_start_kinds).
std::string StartKindOf(const EnvResults& e, const std::string& agent) {
  auto kind = e.tune_start_kinds.find(agent);
  return kind == e.tune_start_kinds.end() || kind->second.empty()
             ? std::string(tune::StartKindName(tune::StartKind::kImitation))
             : kind->second;
}

bool IsImitation(const std::string& kind) {
  return kind == tune::StartKindName(tune::StartKind::kImitation);
}

// A start kind for the table's "start" column (plain text): "bc tree", "exhaustive grid", or the
// raw name of a kind this report does not know.
std::string StartLabel(const std::string& kind) {
  if (IsImitation(kind)) return "bc tree";
  if (kind == tune::StartKindName(tune::StartKind::kExhaustiveGrid)) return "exhaustive grid";
  return kind;
}

// A start kind for a tree's label, "start of <tuned tree> (<this>)" (plain text).
std::string StartMethod(const std::string& kind) {
  if (IsImitation(kind)) return "behaviour cloning";
  if (kind == tune::StartKindName(tune::StartKind::kExhaustiveGrid)) {
    return "exhaustive grid search";
  }
  return absl::StrCat("start \"", kind, "\"");
}

// A start kind in a sentence, "started from <this>" (HTML).
std::string StartDescription(const std::string& kind) {
  if (IsImitation(kind)) return "the behaviour-cloning tree";
  if (kind == tune::StartKindName(tune::StartKind::kExhaustiveGrid)) {
    return "the exhaustive depth-2 grid search's best tree";
  }
  return absl::StrCat("the start &ldquo;", HtmlEscape(kind), "&rdquo;");
}

// The "Return tuning" table: per tuned tree, its winning start, the start's and the tuned tree's
// search returns, the tuned tree's evaluation return and the behaviour-cloning tree's.
TuningTable TuningTableOf(const EnvResults& e, const std::vector<const AgentResult*>& tuned) {
  TuningTable table;
  std::vector<const AgentResult*> evaluated = tuned;
  for (const AgentResult* a : tuned) {
    TuningRow row;
    row.agent = a->name;
    row.label = a->label;
    row.max_depth = a->max_depth;
    row.start = StartLabel(StartKindOf(e, a->name));
    if (auto s = e.tune_start_search_returns.find(a->name);
        s != e.tune_start_search_returns.end()) {
      row.start_search_return = s->second;
    }
    row.search_return = a->search_return;
    row.evaluation_return = a->mean_return;
    if (a->search_return.has_value()) row.gap = *a->search_return - a->mean_return;
    if (const AgentResult* bc = ImitationCounterpart(e, *a)) {
      row.bc_evaluation_return = bc->mean_return;
      evaluated.push_back(bc);
    }
    table.rows.push_back(std::move(row));
  }
  table.caption = absl::StrCat(
      "Return-tuned trees of ", HtmlEscape(e.env_id),
      ": each was tuned from the behaviour-cloning tree of its depth and, where the tuning tries "
      "more starts, from each of them; the start whose tuned tree scored highest on the tuning's "
      "search set won (<i>start</i>; bc tree: the behaviour-cloning tree). Tuning optimised the "
      "thresholds (and possibly leaf actions and split features) for mean return on the search "
      "set, a fixed set of episodes whose seeds are disjoint from the evaluation seeds. "
      "<i>Start (search)</i> is the winning start's mean return on the search set before tuning "
      "and <i>search</i> the tuned tree's. <i>Evaluation</i> is the tuned tree's mean return and "
      "<i>bc tree (evaluation)</i> that of the behaviour-cloning tree of the same depth (whichever "
      "start won), both on the usual evaluation seeds (",
      EpisodesText(EpisodesOf(evaluated)),
      "); <i>gap</i> = search &minus; evaluation, how much the search set overstates the tree "
      "(its overfit).");
  for (const AgentResult* a : tuned) {
    const std::string kind = StartKindOf(e, a->name);
    if (IsImitation(kind)) continue;
    absl::StrAppend(&table.caption, " ", HtmlEscape(a->label), " started instead from ",
                    StartDescription(kind), ", which tuned higher on the search set.");
  }
  return table;
}

// The "Return tuning" table and, per tuned tree with a start, the start's files (just before the
// tuned tree in plan->trees) and the two figures, start then tuned, appended to plan->figures.
// Precondition: PlanTrees has run (every tuned tree with a fitted tree is in plan->trees).
absl::Status PlanTuning(const EnvResults& e, EnvPlan* plan) {
  const std::vector<const AgentResult*> tuned = TreesOf(e, "tune");
  if (tuned.empty()) return absl::OkStatus();
  plan->tuning = TuningTableOf(e, tuned);
  const std::string& slug = plan->slug;
  for (const AgentResult* a : tuned) {
    auto start = e.tune_starts.find(a->name);
    auto tuned_tree = std::find_if(plan->trees.begin(), plan->trees.end(),
                                   [&](const PlannedTree& t) { return t.agent == a->name; });
    if (start == e.tune_starts.end() || tuned_tree == plan->trees.end()) continue;
    const std::string kind = StartKindOf(e, a->name);
    absl::StatusOr<PlannedTree> start_tree =
        PlanTree(slug, a->name + "-start",
                 absl::StrCat("start of ", a->label, " (", StartMethod(kind), ")"), start->second);
    if (!start_tree.ok()) return start_tree.status();
    plan->figures.push_back(TreeFigure(
        FigureKind::kTuneStart, absl::StrCat("fig-", slug, "-", a->name, "-start"), *start_tree,
        absl::StrCat("Start: ", StartDescription(kind),
                     IsImitation(kind) ? ""
                                       : " (it tuned higher on the search set than the "
                                         "behaviour-cloning tree)",
                     " that ", HtmlEscape(a->label), " started from, ", start_tree->leaves,
                     " leaves.")));
    plan->figures.push_back(TreeFigure(
        FigureKind::kTunedTree, absl::StrCat("fig-", slug, "-", a->name, "-tuned"), *tuned_tree,
        absl::StrCat("Tuned: ", HtmlEscape(a->label), ", ", tuned_tree->leaves,
                     " leaves, mean return ", Fixed(a->mean_return, 1), " on the evaluation seeds",
                     a->search_return.has_value()
                         ? absl::StrCat(" (", Fixed(*a->search_return, 1), " on the search set)")
                         : "",
                     ".")));
    plan->trees.insert(tuned_tree, *std::move(start_tree));
  }
  return absl::OkStatus();
}

// The weights by logit row, named by action. Fails for a model of another environment.
absl::StatusOr<LogRegWeights> WeightsOf(const std::string& env_id, const envs::EnvSpec& spec,
                                        const students::LogisticRegression& model) {
  if (model.env_id() != env_id || model.coef().cols() != spec.obs_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " logreg: a logistic regression of ", model.env_id()));
  }
  auto action_name = [&](int a) {
    return a >= 0 && a < spec.num_actions() ? spec.action_names[a] : std::to_string(a);
  };
  const std::vector<int>& classes = model.classes();
  LogRegWeights w;
  w.standardized = model.standardized();
  w.features = spec.observation_names;
  for (int r = 0; r < model.coef().rows(); ++r) {
    if (model.coef().rows() == 1 && classes.size() == 2) {
      w.logits.push_back(
          absl::StrCat("log-odds of ", action_name(classes[1]), " vs ", action_name(classes[0])));
    } else {
      w.logits.push_back(static_cast<size_t>(r) < classes.size() ? action_name(classes[r])
                                                                 : std::to_string(r));
    }
    w.weights.emplace_back();
    w.per_std.emplace_back();
    for (int c = 0; c < model.coef().cols(); ++c) {
      w.weights.back().push_back(model.coef()(r, c));
      // A standardised model's weights are per standard deviation already.
      const double sd = w.standardized || static_cast<size_t>(c) >= model.feature_std().size()
                            ? 1.0
                            : model.feature_std()[c];
      w.per_std.back().push_back(model.coef()(r, c) * sd);
    }
  }
  return w;
}

// The linear student's coefficients by action component, the intercept last. Fails for a model of
// another environment.
absl::StatusOr<LogRegWeights> LinearWeightsOf(const std::string& env_id, const envs::EnvSpec& spec,
                                              const students::LinearStudent& model) {
  if (model.env_id() != env_id || model.obs_dim() != spec.obs_dim() ||
      model.action_dim() != spec.action_dim() ||
      model.coef().size() != static_cast<size_t>(spec.obs_dim() * spec.action_dim())) {
    return absl::InvalidArgumentError(
        absl::StrCat(env_id, " linear: a linear student of ", model.env_id()));
  }
  LogRegWeights w;
  w.row_header = "action";
  w.features = spec.observation_names;
  w.features.push_back("intercept");
  for (int k = 0; k < model.action_dim(); ++k) {
    w.logits.push_back(spec.action_names[k]);
    w.weights.emplace_back(model.coef().begin() + k * spec.obs_dim(),
                           model.coef().begin() + (k + 1) * spec.obs_dim());
    w.weights.back().push_back(model.intercept()[k]);
  }
  return w;
}

// The linear student's coefficients (`linear`) or the logistic regression's weights, as a grouped
// bar chart per feature.
PlannedFigure WeightsFigure(const std::string& env_id, const std::string& slug,
                            const LogRegWeights& w, bool linear) {
  GroupedBarChart chart;
  chart.title = linear ? absl::StrCat(env_id, ": linear-student coefficients")
                       : absl::StrCat(env_id, ": logistic-regression weights, standardised");
  chart.y_label =
      linear ? "coefficient (action units per feature unit)" : "logit change per feature std";
  chart.categories = w.features;
  chart.series = w.logits;
  chart.values = linear ? w.weights : w.per_std;
  const std::string name = linear ? "-linear-weights" : "-logreg-weights";
  return ChartFigure(
      FigureKind::kLogRegWeights, absl::StrCat("fig-", slug, name),
      absl::StrCat("figures/", slug, name),
      linear ? "Coefficients of the linear student (least squares on raw features) per action "
               "component, and its intercept; its action is clipped to the action box."
             : absl::StrCat(
                   "Weights of the logistic regression per action's logit, standardised: each "
                   "is the change of the logit for one training standard deviation of its "
                   "feature, so features of different scales compare",
                   w.standardized ? " (the model was fitted on standardised features)"
                                  : "; the table below gives the weights on raw features, as "
                                    "the model applies them",
                   "."),
      chart);
}

absl::StatusOr<EnvPlan> PlanEnv(const EnvResults& e) {
  absl::StatusOr<const envs::EnvSpec*> found = envs::FindEnv(e.env_id);
  if (!found.ok()) return absl::InvalidArgumentError(std::string(found.status().message()));
  const envs::EnvSpec& spec = **found;
  // Every tree is checked, not only those of listed agents: results.json exports them all.
  for (const auto& [name, tree] : e.trees) {
    if (absl::Status s = CheckTree(e.env_id, name, tree); !s.ok()) return s;
  }
  for (const auto& [name, tree] : e.tune_starts) {
    if (absl::Status s = CheckTree(e.env_id, name + "-start", tree); !s.ok()) return s;
  }
  for (const auto& [name, tree] : e.regression_trees) {
    if (absl::Status s = CheckTree(e.env_id, name, tree); !s.ok()) return s;
  }
  for (const auto& [method, map] : e.policy_maps) {
    if (!IsPlainName(method) || map.env_id != e.env_id) {
      return absl::InvalidArgumentError(absl::StrCat(e.env_id, " policy map '", method,
                                                     "': not a plain name or of ", map.env_id));
    }
  }
  EnvPlan plan;
  plan.env_id = e.env_id;
  plan.slug = EnvSlug(e.env_id);
  plan.reward_threshold = spec.reward_threshold;
  plan.has_reward_threshold = spec.has_reward_threshold;
  plan.continuous = spec.continuous_actions();
  plan.episodes = EpisodesOf(e.agents);
  plan.figures.push_back(ReturnsFigure(e, spec, plan.slug));
  if (absl::Status s = PlanTrees(e, spec, e.trees, &plan); !s.ok()) return s;
  if (absl::Status s = PlanTrees(e, spec, e.regression_trees, &plan); !s.ok()) return s;
  if (std::optional<PlannedFigure> frontier = FrontierFigure(
          e,
          spec.has_reward_threshold ? std::optional<double>(spec.reward_threshold) : std::nullopt,
          plan.slug)) {
    plan.figures.push_back(*std::move(frontier));
  }
  PlanPolicyMaps(e, &plan);
  if (e.linear.has_value()) {
    absl::StatusOr<LogRegWeights> weights = LinearWeightsOf(e.env_id, spec, *e.linear);
    if (!weights.ok()) return weights.status();
    plan.figures.push_back(WeightsFigure(e.env_id, plan.slug, *weights, /*linear=*/true));
    plan.logreg = *std::move(weights);
  }
  if (e.logreg.has_value()) {
    absl::StatusOr<LogRegWeights> weights = WeightsOf(e.env_id, spec, *e.logreg);
    if (!weights.ok()) return weights.status();
    plan.figures.push_back(WeightsFigure(e.env_id, plan.slug, *weights, /*linear=*/false));
    plan.logreg = *std::move(weights);
  }
  if (absl::Status s = PlanTuning(e, &plan); !s.ok()) return s;
  return plan;
}

absl::Status CheckPathsUnique(const ReportPlan& plan) {
  std::set<std::string> seen;
  for (const std::string& path : ReportPaths(plan)) {
    if (!seen.insert(path).second) {
      return absl::InvalidArgumentError(absl::StrCat("two report files would be ", path));
    }
  }
  return absl::OkStatus();
}

}  // namespace

std::string EnvSlug(const std::string& env_id) {
  std::string slug;
  for (char c : env_id) {
    slug += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
  }
  return slug;
}

absl::StatusOr<ReportPlan> PlanReport(const ReportInput& input) {
  ReportPlan plan;
  plan.command = input.command.empty() ? "xrlctl pipeline" : input.command;
  std::vector<const AgentResult*> paper;
  for (const EnvResults& e : input.envs) {
    absl::StatusOr<EnvPlan> env = PlanEnv(e);
    if (!env.ok()) return env.status();
    plan.envs.push_back(*std::move(env));
    for (const AgentResult* a : PaperAgents(e)) paper.push_back(a);
  }
  plan.summary_episodes = EpisodesOf(paper);
  // Invariant: every tree has passed CheckTree, so ToJson's tree export is well-defined.
  absl::StatusOr<std::string> json = Dump(ToJson(input), "results.json");
  if (!json.ok()) return json.status();
  plan.results_json = {"results.json", *std::move(json)};
  plan.results_csv = {"results.csv", ResultsCsv(input)};
  if (absl::Status s = CheckPathsUnique(plan); !s.ok()) return s;
  return plan;
}

std::vector<ReportFile> SourceFiles(const ReportPlan& plan) {
  std::vector<ReportFile> files;
  for (const EnvPlan& env : plan.envs) {
    for (const PlannedFigure& f : env.figures) {
      if (!f.drawn_by_dot()) files.push_back({f.source, f.script});
    }
    for (const PlannedTree& t : env.trees) {
      files.push_back(t.dot);
      files.push_back(t.rules_json);
      files.push_back(t.rules_text);
    }
  }
  return files;
}

std::vector<std::string> ReportPaths(const ReportPlan& plan) {
  std::vector<std::string> paths = {"index.html"};
  for (const ReportFile& f : SourceFiles(plan)) paths.push_back(f.path);
  for (const EnvPlan& env : plan.envs) {
    std::set<std::string> shown;
    for (const PlannedFigure& f : env.figures) {
      if (!shown.insert(f.base).second) continue;  // a picture two figures show
      paths.push_back(f.base + ".svg");
      paths.push_back(f.base + ".png");
    }
    for (const PlannedTree& t : env.trees) {
      if (!shown.contains(t.base)) paths.push_back(t.base + ".svg");
    }
  }
  paths.push_back(plan.results_json.path);
  paths.push_back(plan.results_csv.path);
  return paths;
}

}  // namespace xrl::report
