// The report plan: which figures, captions and paths, without gnuplot or dot.
#include "core/report/report_plan.h"

#include <gtest/gtest.h>

#include <set>

#include "core/explain/tree_export.h"
#include "core/report/charts.h"
#include "core/students/logistic_regression.h"
#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

using testing::AddDaggerTrees;
using testing::AddTunedTrees;
using testing::Agent;
using testing::CartPoleInput;
using testing::CartPoleStump;

std::vector<FigureKind> KindsOf(const EnvPlan& env) {
  std::vector<FigureKind> kinds;
  for (const PlannedFigure& f : env.figures) kinds.push_back(f.kind);
  return kinds;
}

const PlannedFigure* FindFigure(const EnvPlan& env, FigureKind kind) {
  for (const PlannedFigure& f : env.figures) {
    if (f.kind == kind) return &f;
  }
  return nullptr;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ReportPlanTest, PaperAgentsGetThePapersFigures) {
  absl::StatusOr<ReportPlan> plan = PlanReport(CartPoleInput());
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->envs.size(), 1u);
  const EnvPlan& env = plan->envs[0];
  EXPECT_EQ(env.slug, "cartpole-v1");
  EXPECT_EQ(env.reward_threshold, 475.0);
  // The depth-3 tree solves CartPole, so no separate "smallest tree" figure; one method and
  // depths up to 3, so no frontier.
  EXPECT_EQ(KindsOf(env), (std::vector<FigureKind>{FigureKind::kReturns, FigureKind::kImportances,
                                                   FigureKind::kTree, FigureKind::kLogRegWeights}));
  EXPECT_EQ(plan->command, "xrlctl pipeline --env CartPole-v1");

  const PlannedFigure& returns = env.figures[0];
  EXPECT_EQ(returns.id, "fig-cartpole-v1-returns");
  EXPECT_EQ(returns.base, "figures/cartpole-v1-returns");
  EXPECT_EQ(returns.source, "figures/cartpole-v1-returns.gp");
  EXPECT_TRUE(Contains(returns.caption, "(the paper's Figure 1)")) << returns.caption;
  EXPECT_TRUE(Contains(returns.script, "set output \"figures/cartpole-v1-returns.svg\""));
  EXPECT_TRUE(Contains(returns.script, "\"logistic regression\" 300.0 150.0 "));
  EXPECT_TRUE(Contains(env.figures[1].caption, "(the paper's Figure 2)"));
  EXPECT_TRUE(Contains(env.figures[2].caption, "(the paper's Figure 3)"));
  EXPECT_EQ(env.figures[2].source, "figures/cartpole-v1-tree-d3.dot");
  EXPECT_TRUE(env.figures[2].script.empty());

  ASSERT_EQ(env.trees.size(), 2u);
  EXPECT_EQ(env.trees[0].agent, "tree-d1");
  EXPECT_EQ(env.trees[1].rules_json.path, "rules/cartpole-v1-tree-d3.json");
  EXPECT_EQ(env.trees[1].rules_json.content,
            explain::TreeRulesJson(CartPoleInput().envs[0].trees.at("tree-d3")).dump(2));
  EXPECT_EQ(env.trees[1].leaves, 8);
  EXPECT_TRUE(Contains(env.trees[1].rules_text.content, "|--- Pole Angular Velocity <="));
}

TEST(ReportPlanTest, ModelsThatAreAbsentGetNoFigures) {
  ReportInput input = CartPoleInput();
  input.envs[0].logreg.reset();
  input.envs[0].trees.erase("tree-d3");
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(KindsOf(plan->envs[0]), std::vector<FigureKind>{FigureKind::kReturns});
  EXPECT_FALSE(plan->envs[0].logreg.has_value());
  ASSERT_EQ(plan->envs[0].trees.size(), 1u);  // tree-d1: rules and a picture, no figure
}

TEST(ReportPlanTest, LogRegWeightsNameTheLogitAndEveryFeature) {
  absl::StatusOr<ReportPlan> plan = PlanReport(CartPoleInput());
  ASSERT_TRUE(plan.ok()) << plan.status();
  const LogRegWeights& w = *plan->envs[0].logreg;
  EXPECT_EQ(w.logits, std::vector<std::string>{"log-odds of Push cart to the right vs Push cart "
                                               "to the left"});
  EXPECT_EQ(w.features.size(), 4u);
  ASSERT_EQ(w.weights.size(), 1u);
  EXPECT_EQ(w.weights[0][3], CartPoleInput().envs[0].logreg->coef()(0, 3));
  EXPECT_FALSE(w.standardized);
}

TEST(ReportPlanTest, CaptionsCarryTheRealEpisodeCount) {
  absl::StatusOr<ReportPlan> plan = PlanReport(CartPoleInput(/*episodes=*/3));
  ASSERT_TRUE(plan.ok()) << plan.status();
  const PlannedFigure& returns = plan->envs[0].figures[0];
  EXPECT_TRUE(Contains(returns.caption, "each student over 3 episodes,")) << returns.caption;
  EXPECT_TRUE(Contains(returns.script, "mean return over 3 episodes")) << returns.script;
  EXPECT_FALSE(Contains(returns.caption + returns.script, "100 episodes"));
  EXPECT_EQ(plan->envs[0].episodes.most, 3);
  EXPECT_EQ(plan->summary_episodes.fewest, 3);

  // Agents evaluated over different counts: the captions say so.
  ReportInput mixed = CartPoleInput(/*episodes=*/3);
  mixed.envs[0].agents[0].episodes = 100;  // the teacher
  plan = PlanReport(mixed);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(Contains(plan->envs[0].figures[0].caption,
                       "over 3 to 100 episodes (the count differs by agent),"))
      << plan->envs[0].figures[0].caption;
  EXPECT_FALSE(plan->envs[0].episodes.uniform());
}

TEST(ReportPlanTest, FrontierOnlyWithSeveralMethodsOrDeepTrees) {
  // Two methods: the frontier, with the episode count of the trees it plots.
  ReportInput input = CartPoleInput(/*episodes=*/3);
  AddDaggerTrees(&input.envs[0], /*episodes=*/3);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const PlannedFigure* frontier = FindFigure(plan->envs[0], FigureKind::kFrontier);
  ASSERT_NE(frontier, nullptr);
  EXPECT_EQ(frontier->id, "fig-cartpole-v1-frontier");
  EXPECT_TRUE(Contains(frontier->caption, "Mean return over 3 episodes against"));
  EXPECT_TRUE(Contains(frontier->script, "\"mean return (3 episodes)\""));
  EXPECT_TRUE(Contains(frontier->script, "title \"DAgger\""));

  // One method, but a tree deeper than the paper's 4: the frontier too.
  input = CartPoleInput();
  input.envs[0].agents[2].max_depth = 6;  // tree-d3's agent, reported as of max depth 6
  plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_NE(FindFigure(plan->envs[0], FigureKind::kFrontier), nullptr);
}

TEST(ReportPlanTest, SmallestSolvingTreeIsDrawnWhenItIsNotTheDepth3Tree) {
  ReportInput input = CartPoleInput();
  AddDaggerTrees(&input.envs[0]);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const PlannedFigure* smallest = FindFigure(plan->envs[0], FigureKind::kSmallestTree);
  ASSERT_NE(smallest, nullptr);
  EXPECT_EQ(smallest->source, "figures/cartpole-v1-dagger-tree-d1.dot");
  EXPECT_EQ(smallest->caption,
            "The smallest tree that solves CartPole-v1: DAgger tree d1, 2 leaves, mean return "
            "480.0.");
}

TEST(ReportPlanTest, PathsAreRelativeAndUnique) {
  ReportInput input = CartPoleInput();
  AddDaggerTrees(&input.envs[0]);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const std::vector<std::string> paths = ReportPaths(*plan);
  ASSERT_FALSE(paths.empty());
  EXPECT_EQ(paths.front(), "index.html");
  std::set<std::string> unique;
  for (const std::string& p : paths) {
    EXPECT_NE(p.front(), '/') << p;
    EXPECT_FALSE(Contains(p, "..")) << p;
    EXPECT_TRUE(p == "index.html" || p.starts_with("figures/") || p.starts_with("rules/") ||
                p.starts_with("results."))
        << p;
    EXPECT_TRUE(unique.insert(p).second) << p;
  }
  // Sources, the pictures of each figure and of each tree, results: 6 figures (returns,
  // importances, tree-d3, smallest, frontier, logreg) x 2 pictures, 4 trees x 3 sources + 4
  // charts, 2 tree pictures that are no figure, index.html and the two results files.
  EXPECT_EQ(paths.size(), 1u + 4 + 12 + 12 + 2 + 2);
  std::set<std::string> ids;
  for (const PlannedFigure& f : plan->envs[0].figures) EXPECT_TRUE(ids.insert(f.id).second);
}

TEST(ReportPlanTest, SourcesHoldEveryChartScriptAndTreeFile) {
  absl::StatusOr<ReportPlan> plan = PlanReport(CartPoleInput());
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::map<std::string, std::string> sources;
  for (const ReportFile& f : SourceFiles(*plan)) sources[f.path] = f.content;
  for (const PlannedFigure& f : plan->envs[0].figures) {
    ASSERT_TRUE(sources.contains(f.source)) << f.source;
    if (!f.drawn_by_dot()) {
      EXPECT_EQ(sources[f.source], f.script);
    }
  }
  EXPECT_TRUE(sources["figures/cartpole-v1-tree-d1.dot"].starts_with("digraph Tree {"));
  EXPECT_EQ(plan->results_json.path, "results.json");
  EXPECT_EQ(plan->results_json.content, ToJson(CartPoleInput()).dump(2));
  EXPECT_EQ(plan->results_csv.content, ResultsCsv(CartPoleInput()));
}

const PlannedTree* FindTree(const EnvPlan& env, const std::string& agent) {
  for (const PlannedTree& t : env.trees) {
    if (t.agent == agent) return &t;
  }
  return nullptr;
}

TEST(ReportPlanTest, TunedTreesGetATableOfTheirReturnsAndTheGapIsSearchMinusEvaluation) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_TRUE(plan->envs[0].tuning.has_value());
  const TuningTable& table = *plan->envs[0].tuning;
  ASSERT_EQ(table.rows.size(), 2u);
  const TuningRow& d1 = table.rows[0];
  EXPECT_EQ(d1.agent, "tune-tree-d1");
  EXPECT_EQ(d1.label, "tuned tree d1");
  EXPECT_EQ(d1.max_depth, 1);
  EXPECT_EQ(d1.start, "bc tree");  // no tune_start_kinds entry: the imitation start
  EXPECT_EQ(d1.start_search_return, 210.0);
  EXPECT_EQ(d1.bc_evaluation_return, 200.5);  // "tree-d1", on the evaluation seeds
  EXPECT_EQ(d1.search_return, 490.0);
  EXPECT_EQ(d1.evaluation_return, 476.0);
  ASSERT_TRUE(d1.gap.has_value());
  EXPECT_DOUBLE_EQ(*d1.gap, 490.0 - 476.0);
  const TuningRow& d2 = table.rows[1];
  EXPECT_EQ(d2.start, "bc tree");
  EXPECT_EQ(d2.start_search_return, std::nullopt);   // not recorded
  EXPECT_EQ(d2.bc_evaluation_return, std::nullopt);  // the fixture has no "tree-d2"
  ASSERT_TRUE(d2.gap.has_value());
  EXPECT_DOUBLE_EQ(*d2.gap, 465.0 - 470.0);  // a search set that understates the tree
  EXPECT_TRUE(Contains(table.caption, "evaluation seeds (100 episodes)")) << table.caption;
  EXPECT_TRUE(Contains(table.caption, "search set")) << table.caption;

  // Without a search return there is no gap to show.
  input.envs[0].agents.back().search_return.reset();
  plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->envs[0].tuning->rows[1].gap, std::nullopt);

  // The caption carries the real episode count.
  input = CartPoleInput(/*episodes=*/3);
  AddTunedTrees(&input.envs[0], /*episodes=*/3);
  plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(Contains(plan->envs[0].tuning->caption, "evaluation seeds (3 episodes)"))
      << plan->envs[0].tuning->caption;
}

TEST(ReportPlanTest, TunedTreesAreDrawnBesideTheirStart) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const EnvPlan& env = plan->envs[0];
  // Two methods (bc, tune): the frontier; the tuned stump is the smallest solving tree; the
  // start-vs-tuned pairs come last.
  EXPECT_EQ(KindsOf(env),
            (std::vector<FigureKind>{FigureKind::kReturns, FigureKind::kImportances,
                                     FigureKind::kTree, FigureKind::kSmallestTree,
                                     FigureKind::kFrontier, FigureKind::kLogRegWeights,
                                     FigureKind::kTuneStart, FigureKind::kTunedTree,
                                     FigureKind::kTuneStart, FigureKind::kTunedTree}));
  const PlannedFigure& start = env.figures[6];
  EXPECT_EQ(start.id, "fig-cartpole-v1-tune-tree-d1-start");
  EXPECT_EQ(start.base, "figures/cartpole-v1-tune-tree-d1-start");
  EXPECT_EQ(start.source, "figures/cartpole-v1-tune-tree-d1-start.dot");
  EXPECT_TRUE(Contains(start.caption, "tuned tree d1 started from, 2 leaves")) << start.caption;
  const PlannedFigure& tuned = env.figures[7];
  EXPECT_EQ(tuned.id, "fig-cartpole-v1-tune-tree-d1-tuned");
  EXPECT_EQ(tuned.source, "figures/cartpole-v1-tune-tree-d1.dot");
  EXPECT_EQ(tuned.caption,
            "Tuned: tuned tree d1, 2 leaves, mean return 476.0 on the evaluation seeds (490.0 on "
            "the search set).");
  EXPECT_TRUE(Contains(FindFigure(env, FigureKind::kFrontier)->script, "title \"return tuning\""));

  // The start's files, just before its tuned tree.
  const PlannedTree* start_tree = FindTree(env, "tune-tree-d1-start");
  ASSERT_NE(start_tree, nullptr);
  EXPECT_EQ((start_tree + 1)->agent, "tune-tree-d1");
  EXPECT_EQ(start_tree->label, "start of tuned tree d1 (behaviour cloning)");
  EXPECT_EQ(start_tree->dot.path, start.source);
  EXPECT_EQ(start_tree->dot.content, explain::TreeDot(CartPoleStump()));
  EXPECT_EQ(start_tree->rules_json.path, "rules/cartpole-v1-tune-tree-d1-start.json");
  EXPECT_EQ(start_tree->rules_json.content, explain::TreeRulesJson(CartPoleStump()).dump(2));
  EXPECT_EQ(start_tree->rules_text.path, "rules/cartpole-v1-tune-tree-d1-start.txt");
  EXPECT_NE(FindTree(env, "tune-tree-d2-start"), nullptr);

  // The tuned stump's picture is in two figures (smallest, tuned) but listed once.
  EXPECT_EQ(FindFigure(env, FigureKind::kSmallestTree)->base, tuned.base);
  std::set<std::string> unique;
  for (const std::string& p : ReportPaths(*plan)) EXPECT_TRUE(unique.insert(p).second) << p;
  EXPECT_TRUE(unique.contains("figures/cartpole-v1-tune-tree-d1.png"));
  EXPECT_TRUE(unique.contains("figures/cartpole-v1-tune-tree-d2-start.png"));
  EXPECT_TRUE(unique.contains("rules/cartpole-v1-tune-tree-d2-start.txt"));
  EXPECT_TRUE(Contains(plan->results_json.content, "\"tune_start_rules\""));

  // A tuned tree without a recorded start: a row in the table, no figures.
  input.envs[0].tune_starts.erase("tune-tree-d2");
  plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->envs[0].tuning->rows.size(), 2u);
  EXPECT_EQ(plan->envs[0].figures.size(), 8u);
  EXPECT_EQ(FindTree(plan->envs[0], "tune-tree-d2-start"), nullptr);
}

TEST(ReportPlanTest, AStartFromTheExhaustiveGridIsNamedAsSuch) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  input.envs[0].tune_start_kinds.emplace("tune-tree-d2", "exhaustive_grid");
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const EnvPlan& env = plan->envs[0];
  EXPECT_TRUE(Contains(env.tuning->caption,
                       "tuned tree d2 started instead from the exhaustive depth-2 grid search"))
      << env.tuning->caption;
  EXPECT_FALSE(Contains(env.tuning->caption, "tuned tree d1 started instead"));
  EXPECT_EQ(FindTree(env, "tune-tree-d2-start")->label,
            "start of tuned tree d2 (exhaustive grid search)");
  EXPECT_EQ(FindTree(env, "tune-tree-d1-start")->label,
            "start of tuned tree d1 (behaviour cloning)");
  // The table names each row's winning start; an explicit "imitation" is the bc tree too.
  ASSERT_EQ(env.tuning->rows.size(), 2u);
  EXPECT_EQ(env.tuning->rows[0].start, "bc tree");
  EXPECT_EQ(env.tuning->rows[1].start, "exhaustive grid");
  const PlannedFigure* d2_start = nullptr;
  for (const PlannedFigure& f : env.figures) {
    if (f.id == "fig-cartpole-v1-tune-tree-d2-start") d2_start = &f;
  }
  ASSERT_NE(d2_start, nullptr);
  EXPECT_TRUE(Contains(d2_start->caption, "exhaustive depth-2 grid search's best tree"))
      << d2_start->caption;

  // An explicit "imitation" is the bc tree too.
  input.envs[0].tune_start_kinds.emplace("tune-tree-d1", "imitation");
  plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->envs[0].tuning->rows[0].start, "bc tree");
  EXPECT_EQ(FindTree(plan->envs[0], "tune-tree-d1-start")->label,
            "start of tuned tree d1 (behaviour cloning)");
  EXPECT_FALSE(Contains(plan->envs[0].tuning->caption, "tuned tree d1 started instead"));
}

TEST(ReportPlanTest, TheWinningStartsColumnsComeFromItsOwnFigures) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  EnvResults& e = input.envs[0];
  e.tune_start_kinds.emplace("tune-tree-d1", "exhaustive_grid");
  e.tune_start_search_returns["tune-tree-d1"] = 321.5;
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const TuningRow& d1 = plan->envs[0].tuning->rows[0];
  EXPECT_EQ(d1.start, "exhaustive grid");
  EXPECT_EQ(d1.start_search_return, 321.5);  // the winner's, not the bc tree's
  // The bc tree's evaluation stays in its own column, whichever start won.
  EXPECT_EQ(d1.bc_evaluation_return, 200.5);
  EXPECT_EQ(d1.evaluation_return, 476.0);
  EXPECT_TRUE(Contains(plan->envs[0].tuning->caption, "<i>bc tree (evaluation)</i>"))
      << plan->envs[0].tuning->caption;
  EXPECT_TRUE(Contains(plan->envs[0].tuning->caption, "whichever start won"));
}

TEST(ReportPlanTest, AStartOfAKindTheReportDoesNotKnowIsShownByItsName) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  input.envs[0].tune_start_kinds.emplace("tune-tree-d1", "restarts<2>");
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const EnvPlan& env = plan->envs[0];
  EXPECT_EQ(env.tuning->rows[0].start, "restarts<2>");  // plain text, escaped by the page
  EXPECT_EQ(env.tuning->rows[1].start, "bc tree");
  EXPECT_TRUE(Contains(env.tuning->caption,
                       "tuned tree d1 started instead from the start &ldquo;restarts&lt;2&gt;"
                       "&rdquo;, which tuned higher on the search set."))
      << env.tuning->caption;
  EXPECT_EQ(FindTree(env, "tune-tree-d1-start")->label,
            "start of tuned tree d1 (start \"restarts<2>\")");
  ASSERT_GE(env.figures.size(), 8u);
  const PlannedFigure& start = env.figures[6];
  ASSERT_EQ(start.id, "fig-cartpole-v1-tune-tree-d1-start");
  EXPECT_TRUE(Contains(start.caption,
                       "Start: the start &ldquo;restarts&lt;2&gt;&rdquo; (it tuned "
                       "higher on the search set than the behaviour-cloning tree)"))
      << start.caption;
}

TEST(ReportPlanTest, WithoutTunedTreesThereIsNoTuningTableOrFigure) {
  for (bool dagger : {false, true}) {
    ReportInput input = CartPoleInput();
    if (dagger) AddDaggerTrees(&input.envs[0]);
    absl::StatusOr<ReportPlan> plan = PlanReport(input);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_FALSE(plan->envs[0].tuning.has_value());
    for (const PlannedFigure& f : plan->envs[0].figures) {
      EXPECT_NE(f.kind, FigureKind::kTuneStart) << f.id;
      EXPECT_NE(f.kind, FigureKind::kTunedTree) << f.id;
    }
    for (const PlannedTree& t : plan->envs[0].trees) EXPECT_FALSE(t.agent.ends_with("-start"));
    EXPECT_FALSE(Contains(plan->results_json.content, "tune_start_rules"));
  }
}

// The InvalidArgumentError message PlanReport gives for `input`, or "not refused".
std::string Refusal(const ReportInput& input) {
  absl::Status s = PlanReport(input).status();
  if (s.code() != absl::StatusCode::kInvalidArgument) return "not refused: " + s.ToString();
  return std::string(s.message());
}

TEST(ReportPlanTest, RefusesInputItCannotDraw) {
  ReportInput bad = CartPoleInput();
  bad.envs[0].env_id = "Pong-v5";
  EXPECT_TRUE(Contains(Refusal(bad), "Pong-v5")) << Refusal(bad);

  const students::DecisionTree stump = CartPoleStump();
  auto with_tree_d1 = [](const students::DecisionTree& tree) {
    ReportInput input = CartPoleInput();
    input.envs[0].trees.erase("tree-d1");
    input.envs[0].trees.emplace("tree-d1", tree);
    return input;
  };
  bad = with_tree_d1(
      students::DecisionTree("Acrobot-v1", 6, 3, {students::TreeNode{.value = {1, 0, 0}}}));
  EXPECT_TRUE(Contains(Refusal(bad), "tree-d1: a tree of Acrobot-v1")) << Refusal(bad);

  std::vector<students::TreeNode> nodes = stump.nodes();
  nodes[0].right = 7;  // a child index out of range
  bad = with_tree_d1(students::DecisionTree("CartPole-v1", 4, 2, nodes));
  EXPECT_TRUE(Contains(Refusal(bad), "CartPole-v1 tree-d1: ")) << Refusal(bad);

  nodes = stump.nodes();
  nodes[2].action = 5;  // beyond the environment's two actions
  bad = with_tree_d1(students::DecisionTree("CartPole-v1", 4, 2, nodes));
  EXPECT_TRUE(Contains(Refusal(bad), "action is out of range")) << Refusal(bad);

  bad = CartPoleInput();  // an agent name that would leave the report's directories
  bad.envs[0].agents[1].name = "../../etc/x";
  bad.envs[0].trees.emplace("../../etc/x", stump);
  EXPECT_TRUE(Contains(Refusal(bad), "not a plain file-name part")) << Refusal(bad);

  bad = CartPoleInput();  // the same environment twice: the same file names
  bad.envs.push_back(bad.envs[0]);
  EXPECT_TRUE(Contains(Refusal(bad), "two report files would be figures/cartpole-v1-returns.gp"))
      << Refusal(bad);

  bad = CartPoleInput();  // a logistic regression of another environment
  bad.envs[0].env_id = "MountainCar-v0";
  bad.envs[0].trees.clear();
  EXPECT_TRUE(Contains(Refusal(bad), "a logistic regression of CartPole-v1")) << Refusal(bad);

  bad = CartPoleInput();  // a tuned tree's start of another environment
  AddTunedTrees(&bad.envs[0]);
  bad.envs[0].tune_starts.at("tune-tree-d1") =
      students::DecisionTree("Acrobot-v1", 6, 3, {students::TreeNode{.value = {1, 0, 0}}});
  EXPECT_TRUE(Contains(Refusal(bad), "tune-tree-d1-start: a tree of Acrobot-v1")) << Refusal(bad);

  bad = CartPoleInput();  // not UTF-8: nlohmann's dump throws, the plan refuses
  bad.envs[0].agents[0].label = "teacher \xff";
  EXPECT_TRUE(Contains(Refusal(bad), "results.json: ")) << Refusal(bad);
}

TEST(ReportPlanTest, EnvSlugLowercasesAndReplacesPunctuation) {
  EXPECT_EQ(EnvSlug("CartPole-v1"), "cartpole-v1");
  EXPECT_EQ(EnvSlug("A b/c"), "a-b-c");
}

}  // namespace
}  // namespace xrl::report

namespace xrl::report {
namespace {

TEST(ReportPlanTest, TheWeightChartShowsStandardisedWeightsWithItsKeyBelowTheBars) {
  const ReportInput input = CartPoleInput();
  const ReportPlan plan = *PlanReport(input);
  const EnvPlan& env = plan.envs[0];
  ASSERT_TRUE(env.logreg.has_value());
  const students::LogisticRegression& model = *input.envs[0].logreg;
  ASSERT_FALSE(model.standardized());  // fitted on raw features
  const LogRegWeights& w = *env.logreg;
  ASSERT_EQ(w.per_std.size(), w.weights.size());
  for (size_t r = 0; r < w.weights.size(); ++r) {
    for (size_t c = 0; c < w.weights[r].size(); ++c) {
      EXPECT_DOUBLE_EQ(w.weights[r][c], model.coef()(r, c));
      EXPECT_DOUBLE_EQ(w.per_std[r][c], model.coef()(r, c) * model.feature_std()[c]) << r << c;
    }
  }
  const PlannedFigure* figure = nullptr;
  for (const PlannedFigure& f : env.figures) {
    if (f.kind == FigureKind::kLogRegWeights) figure = &f;
  }
  ASSERT_NE(figure, nullptr);
  EXPECT_NE(figure->script.find("logistic-regression weights, standardised"), std::string::npos);
  EXPECT_NE(figure->script.find("logit change per feature std"), std::string::npos);
  EXPECT_NE(figure->script.find("set key below"), std::string::npos);
  EXPECT_EQ(figure->script.find("set key top right"), std::string::npos);
  EXPECT_NE(figure->caption.find("one training standard deviation"), std::string::npos);
  EXPECT_NE(figure->caption.find("weights on raw features"), std::string::npos);
}

}  // namespace
}  // namespace xrl::report
