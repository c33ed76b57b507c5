// The report of a continuous-action environment: regression-tree rules and figures, the linear
// student's coefficients, policy maps, and distances to the teacher instead of agreement rates.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "absl/strings/str_split.h"
#include "core/envs/registry.h"
#include "core/report/report_page.h"
#include "core/report/report_plan.h"
#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

students::TreeNode Node(int feature, double threshold, int left, int right, double value) {
  students::TreeNode n;
  n.feature = feature;
  n.threshold = threshold;
  n.left = left;
  n.right = right;
  n.samples = 10;
  n.weighted_samples = 10;
  n.impurity = 0.5;
  n.value = {value};
  return n;
}

// Pendulum-v1: the teacher, a regression stump on the angular velocity, and a linear student.
EnvResults PendulumResults() {
  const envs::EnvSpec& spec = **envs::FindEnv("Pendulum-v1");
  EnvResults e;
  e.env_id = "Pendulum-v1";
  e.teacher_timesteps = 2048;
  e.dataset_rows = 400;
  e.agents.push_back(testing::Agent("teacher", "PPO teacher", -180.0, 90.0));
  AgentResult tree = testing::Agent("tree-d1", "tree d1", -900.0, 200.0);
  tree.method = "bc";
  tree.n_leaves = 2;
  tree.depth = 1;
  tree.max_depth = 1;
  tree.action_mae = 0.25;
  tree.action_r_squared = 0.61;
  tree.train_mae = 0.2;
  tree.train_r_squared = 0.7;
  e.agents.push_back(tree);
  AgentResult linear = testing::Agent("linear", "linear regression", -1100.0, 120.0);
  linear.method = "bc";
  linear.action_mae = 0.04;
  linear.action_r_squared = 0.98;
  linear.train_mae = 0.05;
  linear.train_r_squared = 0.97;
  e.agents.push_back(linear);
  e.regression_trees.emplace(
      "tree-d1",
      students::RegressionTree(
          "Pendulum-v1", 3, spec.action_box.low, spec.action_box.high,
          {Node(2, 0.5, 1, 2, 0.0), Node(-1, 0, -1, -1, 1.5), Node(-1, 0, -1, -1, -1.25)}));
  e.linear = students::LinearStudent("Pendulum-v1", 3, {-1.0, -0.5, -0.25}, {0.125},
                                     spec.action_box.low, spec.action_box.high);
  const students::RegressionTree& t = e.regression_trees.at("tree-d1");
  absl::StatusOr<PolicyMap> map = ComputePolicyMap(
      "Pendulum-v1",
      {{"teacher", "PPO teacher", [](std::span<const float> obs) { return -obs[2] / 4.0; }},
       {"tree-d1", "tree d1", [&t](std::span<const float> obs) { return t.Predict(obs)[0]; },
        &t.nodes()}},
      {.nx = 16, .ny = 16, .trajectories = 1});
  EXPECT_TRUE(map.ok()) << map.status();
  if (map.ok()) e.policy_maps.emplace("bc", *std::move(map));
  return e;
}

TEST(ContinuousReportTest, PlanHasRegressionRulesLinearWeightsAndPolicyMaps) {
  ReportInput input;
  input.envs.push_back(PendulumResults());
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  const EnvPlan& env = plan->envs[0];
  EXPECT_TRUE(env.continuous);
  EXPECT_FALSE(env.has_reward_threshold);
  std::vector<FigureKind> kinds;
  for (const PlannedFigure& f : env.figures) kinds.push_back(f.kind);
  EXPECT_EQ(kinds, (std::vector<FigureKind>{FigureKind::kReturns, FigureKind::kPolicyMap,
                                            FigureKind::kLogRegWeights}));
  // No solved threshold: the returns chart has no reference line.
  EXPECT_THAT(env.figures[0].script, Not(HasSubstr("solved")));
  EXPECT_EQ(env.figures[1].base, "figures/pendulum-v1-policy-map-bc");
  EXPECT_THAT(env.figures[1].script, HasSubstr("$splits1"));  // the tree's, not the teacher's
  EXPECT_THAT(env.figures[1].caption, HasSubstr("angle"));
  EXPECT_THAT(env.figures[1].caption, HasSubstr("evaluation episode from seed 10000."));
  ASSERT_EQ(env.trees.size(), 1u);
  EXPECT_EQ(env.trees[0].rules_text.path, "rules/pendulum-v1-tree-d1.txt");
  EXPECT_THAT(env.trees[0].rules_text.content, HasSubstr("Angular velocity <= 0.5"));
  EXPECT_THAT(env.trees[0].rules_text.content, HasSubstr("Torque = 1.5"));
  EXPECT_THAT(env.trees[0].rules_json.content, HasSubstr("xrl.regression_tree_rules"));
  ASSERT_TRUE(env.logreg.has_value());
  EXPECT_EQ(env.logreg->row_header, "action");
  EXPECT_EQ(env.logreg->logits, std::vector<std::string>{"Torque"});
  EXPECT_EQ(env.logreg->weights, (std::vector<std::vector<double>>{{-1.0, -0.5, -0.25, 0.125}}));
  EXPECT_EQ(env.logreg->features.back(), "intercept");
  // results.json carries the distances and the regression rules; the CSV its last columns.
  EXPECT_THAT(plan->results_json.content, HasSubstr("\"action_mae\": 0.25"));
  EXPECT_THAT(plan->results_json.content, HasSubstr("\"regression_tree_rules\""));
  const std::vector<std::string> lines =
      absl::StrSplit(plan->results_csv.content, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_TRUE(lines[2].ends_with(",0.25,0.61,0.2,0.7")) << lines[2];
  EXPECT_TRUE(lines[1].ends_with(",,,,")) << lines[1];  // the teacher
  const std::vector<std::string> paths = ReportPaths(*plan);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "figures/pendulum-v1-policy-map-bc.png"),
            paths.end());
}

TEST(ContinuousReportTest, PageShowsDistancesNotPercentagesAndMixesWithDiscrete) {
  ReportInput input = testing::CartPoleInput();
  input.envs.push_back(PendulumResults());
  // A depth-2 tree for the targets table (its row's verdict).
  AgentResult d2 = *input.envs[1].Find("tree-d1");
  d2.name = "tree-d2";
  d2.label = "tree d2";
  d2.max_depth = 2;
  input.envs[1].agents.push_back(d2);
  absl::StatusOr<ReportPlan> plan = PlanReport(input);
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::map<std::string, std::string> svgs;
  for (const std::string& path : ReportPaths(*plan)) svgs[path] = "<svg/>";
  const std::string html = ReportPage(input, *plan, svgs);
  const size_t start = html.find("<section id=\"pendulum-v1\">");
  ASSERT_NE(start, std::string::npos);
  const std::string pendulum = html.substr(start, html.find("</section>", start) - start);
  EXPECT_THAT(pendulum, HasSubstr("action MAE (on-policy)"));
  EXPECT_THAT(pendulum, HasSubstr("<td class=\"num\">0.2500</td>"));
  EXPECT_THAT(pendulum, HasSubstr("<td class=\"num\">0.610</td>"));
  EXPECT_THAT(pendulum, Not(HasSubstr("%")));
  EXPECT_THAT(pendulum, Not(HasSubstr("fidelity (on-policy)")));
  EXPECT_THAT(pendulum, HasSubstr("No solved threshold"));
  EXPECT_THAT(pendulum, HasSubstr("fig-pendulum-v1-policy-map-bc"));
  EXPECT_THAT(pendulum, HasSubstr(">action</th>"));  // the coefficients table
  // The summary has a column per label of either environment: CartPole's logistic regression and
  // Pendulum's linear regression, each "&ndash;" for the other.
  const std::string summary = html.substr(0, html.find("<h2>Targets"));
  EXPECT_THAT(summary, HasSubstr("logistic regression"));
  EXPECT_THAT(summary, HasSubstr("linear regression"));
  EXPECT_THAT(summary, HasSubstr("&ndash;"));
  EXPECT_THAT(html, HasSubstr("tree d2: -900.0 (no solved threshold)"));  // Pendulum's targets
}

}  // namespace
}  // namespace xrl::report
