// The page, from a plan and stand-in pictures: no gnuplot or dot needed.
#include "core/report/report_page.h"

#include <gtest/gtest.h>

#include "core/util/base64.h"
#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

using testing::AddDaggerTrees;
using testing::AddTunedTrees;
using testing::CartPoleInput;

// Each figure's SVG as "<svg>ID</svg>".
std::map<std::string, std::string> FakeSvgs(const ReportPlan& plan) {
  std::map<std::string, std::string> svgs;
  for (const EnvPlan& env : plan.envs) {
    for (const PlannedFigure& f : env.figures) svgs[f.base + ".svg"] = "<svg>" + f.id + "</svg>";
  }
  return svgs;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ReportPageTest, ShowsEveryFigureInlineWithItsCaption) {
  const ReportInput input = CartPoleInput();
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>"));
  for (const PlannedFigure& f : plan.envs[0].figures) {
    EXPECT_TRUE(Contains(html, "id=\"" + f.id + "\"")) << f.id;
    EXPECT_TRUE(Contains(html, util::Base64Encode("<svg>" + f.id + "</svg>"))) << f.id;
    EXPECT_TRUE(Contains(html, "<figcaption>" + f.caption)) << f.id;
  }
  EXPECT_FALSE(Contains(html, "src=\"figures/")) << "figures must be inline";
  EXPECT_TRUE(Contains(html, "<code>xrlctl pipeline --env CartPole-v1</code>"));
  EXPECT_TRUE(Contains(html, "Summary: mean return &plusmn; std over 100 episodes"));
  EXPECT_TRUE(Contains(html, "Every agent evaluated over 100 episodes;"));
  // Against the reference pipeline (ours / Stable-Baselines3 + scikit-learn) and the targets.
  EXPECT_TRUE(Contains(html, "Against the reference pipeline"));
  EXPECT_TRUE(Contains(html, "500.0 / 500.0"));  // teachers
  EXPECT_TRUE(Contains(html, "498.0 / 499.5"));  // depth-3 trees
  EXPECT_TRUE(Contains(html, "0.4% below the teacher; within 5%, within 2%"));
  // The logistic regression's weights follow its figure; every tree's rules are listed.
  EXPECT_TRUE(Contains(html, "<th class=\"num\">logit</th>"));
  EXPECT_TRUE(Contains(html, "<a href=\"rules/cartpole-v1-tree-d1.txt\">text</a>"));
  EXPECT_TRUE(Contains(html, "|--- Pole Angular Velocity &lt;="));
  EXPECT_FALSE(Contains(html, "Smallest tree that solves"));  // no frontier
}

TEST(ReportPageTest, TreePicturesKeepTheirOwnSizeOnePerRow) {
  const ReportInput input = CartPoleInput();
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html, "figure.tree img { max-width: none; }"));
  int trees = 0;
  for (const PlannedFigure& f : plan.envs[0].figures) {
    const size_t at = html.find("<img class=\"figure\" id=\"" + f.id + "\"");
    ASSERT_NE(at, std::string::npos) << f.id;
    const size_t open = html.rfind("<figure", at);
    const bool tree_class = html.compare(open, 21, "<figure class=\"tree\">") == 0;
    EXPECT_EQ(tree_class, f.drawn_by_dot()) << f.id;
    trees += f.drawn_by_dot();
  }
  EXPECT_GE(trees, 1);
}

TEST(ReportPageTest, AStudentAboveItsTeacherIsSaidToBeAbove) {
  ReportInput input = CartPoleInput();
  input.envs[0].agents[0].mean_return = 496.5;  // the teacher; the depth-3 tree has 498.0
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html, "tree d3: 498.0 (0.3% above the teacher; within 5%, within 2%)"))
      << html.substr(html.find("<h2>Targets"), 600);
  EXPECT_FALSE(Contains(html, "-0.3%"));
}

TEST(ReportPageTest, NamesTheReferenceMeasurementAndSaysWhenItsWorkDiffers) {
  ReportInput input = CartPoleInput();
  ReportPlan plan = *PlanReport(input);
  std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_FALSE(Contains(html, "issue 6"));
  EXPECT_TRUE(Contains(html, "built from Stable-Baselines3 and scikit-learn 1.2.1"));
  EXPECT_TRUE(Contains(html, "2-vCPU AMD EPYC (2.1 GHz) Debian 12 machine"));
  // Three students (trees d1 and d3, a logistic regression) against the reference's five.
  EXPECT_TRUE(Contains(html,
                       "this one took 1.5 s fitting 3 students where the reference "
                       "fitted 5: the two times measure different work"));

  // The reference's work exactly: trees d1-d4 and a logistic regression by behaviour cloning.
  EnvResults& e = input.envs[0];
  for (const auto& [from, to] : {std::pair{"tree-d1", 2}, std::pair{"tree-d3", 4}}) {
    AgentResult a = *e.Find(from);
    a.name = "tree-d" + std::to_string(to);
    a.label = "tree d" + std::to_string(to);
    a.max_depth = to;
    e.trees.emplace(a.name, e.trees.at(from));
    e.agents.push_back(a);
  }
  plan = *PlanReport(input);
  html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html, "this one took 1.5 s for the same work.")) << html;

  // A frontier: DAgger trees roll out and relabel.
  AddDaggerTrees(&e);
  plan = *PlanReport(input);
  html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html, "of them by DAgger, which roll out and evaluate many times"));
  EXPECT_TRUE(Contains(html, "do not compare"));
}

TEST(ReportPageTest, SaysHowManyEpisodesEachAgentHad) {
  ReportInput input = CartPoleInput(/*episodes=*/3);
  ReportPlan plan = *PlanReport(input);
  std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html, "Summary: mean return &plusmn; std over 3 episodes"));
  EXPECT_TRUE(Contains(html, "Every agent evaluated over 3 episodes;"));
  EXPECT_FALSE(Contains(html, "100 episodes"));

  input.envs[0].agents[0].episodes = 100;
  plan = *PlanReport(input);
  html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_TRUE(Contains(html,
                       "Agents evaluated over 3 to 100 episodes (the count differs by "
                       "agent);"));
}

TEST(ReportPageTest, FrontierTableFollowsTheFrontier) {
  ReportInput input = CartPoleInput();
  AddDaggerTrees(&input.envs[0]);
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  const size_t frontier = html.find("id=\"fig-cartpole-v1-frontier\"");
  const size_t table = html.find("smallest solving depth");
  ASSERT_NE(frontier, std::string::npos);
  EXPECT_GT(table, frontier);
  EXPECT_TRUE(Contains(html,
                       "Smallest tree that solves CartPole-v1 (mean return &ge; 475.0): "
                       "<b>DAgger tree d1</b>, 2 leaves, 480.0."));
}

TEST(ReportPageTest, TuningTableAndEachTunedTreeBesideItsStart) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  const size_t section = html.find("<h3>Return tuning</h3>");
  ASSERT_NE(section, std::string::npos);
  EXPECT_GT(section, html.find("id=\"fig-cartpole-v1-logreg-weights\""));
  EXPECT_LT(section, html.find("<h3>Rules of every tree</h3>"));
  EXPECT_TRUE(Contains(html, "<p class=\"tuning\">" + plan.envs[0].tuning->caption + "</p>"));
  EXPECT_TRUE(Contains(html,
                       "<tr><th>tuned tree</th><th class=\"num\">max depth</th><th>start</th><th "
                       "class=\"num\">start (search)</th><th class=\"num\">search</th><th "
                       "class=\"num\">evaluation</th><th class=\"num\">gap (search - "
                       "evaluation)</th><th class=\"num\">bc tree (evaluation)</th></tr>"))
      << html.substr(html.find("<h3>Return tuning</h3>"), 2000);
  // Depth, the winning start, its search return, search, evaluation, gap, the bc tree's
  // evaluation return.
  EXPECT_TRUE(Contains(html,
                       "<tr><td>tuned tree d1</td><td class=\"num\">1</td><td>bc tree</td><td "
                       "class=\"num\">210.0</td><td class=\"num\">490.0</td><td "
                       "class=\"num\">476.0</td><td class=\"num\">14.0</td><td "
                       "class=\"num\">200.5</td></tr>"));
  EXPECT_TRUE(Contains(html,
                       "<tr><td>tuned tree d2</td><td class=\"num\">2</td><td>bc tree</td><td "
                       "class=\"num\">&ndash;</td><td class=\"num\">465.0</td><td "
                       "class=\"num\">470.0</td><td class=\"num\">-5.0</td><td "
                       "class=\"num\">&ndash;</td></tr>"));
  // Each pair side by side, start first, after the table.
  const size_t pair = html.find("<div class=\"tune-pair\"", section);
  ASSERT_NE(pair, std::string::npos);
  const size_t start = html.find("id=\"fig-cartpole-v1-tune-tree-d1-start\"");
  const size_t tuned = html.find("id=\"fig-cartpole-v1-tune-tree-d1-tuned\"");
  EXPECT_LT(pair, start);
  EXPECT_LT(start, tuned);
  EXPECT_LT(tuned, html.find("</div>", pair));
  EXPECT_TRUE(Contains(html, "id=\"fig-cartpole-v1-tune-tree-d2-tuned\""));
  // The tuned stump is also the smallest solving tree; return tuning is in the frontier table.
  EXPECT_TRUE(Contains(html, "id=\"fig-cartpole-v1-smallest\""));
  EXPECT_TRUE(Contains(html, "<b>tuned tree d1</b>, 2 leaves, 476.0."));
  EXPECT_TRUE(Contains(html, "<tr><td>return tuning</td><td class=\"num\">1</td>"));
  // The start's rules are listed with the others.
  EXPECT_TRUE(Contains(html, "<a href=\"rules/cartpole-v1-tune-tree-d1-start.txt\">text</a>"));
  EXPECT_TRUE(Contains(html, "start of tuned tree d1 (behaviour cloning) (2 leaves)"));
}

TEST(ReportPageTest, TuningTableNamesAWinnerOtherThanTheBcTree) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  input.envs[0].tune_start_kinds.emplace("tune-tree-d1", "exhaustive_grid");
  input.envs[0].tune_start_search_returns["tune-tree-d1"] = 321.5;
  input.envs[0].tune_start_kinds.emplace("tune-tree-d2", "restarts<2>");
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  // The grid's start and its search return; the bc tree's evaluation in its own column.
  EXPECT_TRUE(Contains(html,
                       "<tr><td>tuned tree d1</td><td class=\"num\">1</td><td>exhaustive "
                       "grid</td><td class=\"num\">321.5</td><td class=\"num\">490.0</td><td "
                       "class=\"num\">476.0</td><td class=\"num\">14.0</td><td "
                       "class=\"num\">200.5</td></tr>"))
      << html.substr(html.find("<h3>Return tuning</h3>"), 3000);
  // A start the report does not know: its raw name, escaped.
  EXPECT_TRUE(Contains(html,
                       "<tr><td>tuned tree d2</td><td class=\"num\">2</td><td>restarts&lt;2&gt;"
                       "</td>"));
  EXPECT_FALSE(Contains(html, "restarts<2>"));
  EXPECT_TRUE(Contains(html, "tuned tree d1 started instead from the exhaustive depth-2 grid"));
  // Deterministic: the same input gives the same bytes.
  const ReportPlan again = *PlanReport(input);
  EXPECT_EQ(ReportPage(input, again, FakeSvgs(again)), html);
}

TEST(ReportPageTest, NoTuningSectionWithoutTunedTrees) {
  ReportInput input = CartPoleInput();
  AddDaggerTrees(&input.envs[0]);
  const ReportPlan plan = *PlanReport(input);
  const std::string html = ReportPage(input, plan, FakeSvgs(plan));
  EXPECT_FALSE(Contains(html, "Return tuning"));
  EXPECT_FALSE(Contains(html, "tune-pair"));
  EXPECT_FALSE(Contains(html, "return tuning"));
}

}  // namespace
}  // namespace xrl::report
