// The page, from a plan and stand-in pictures: no gnuplot or dot needed.
#include "core/report/report_page.h"

#include <gtest/gtest.h>

#include "core/util/base64.h"
#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

using testing::AddDaggerTrees;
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

}  // namespace
}  // namespace xrl::report
