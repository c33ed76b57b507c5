#include "core/report/agent_selection.h"

#include <gtest/gtest.h>

#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

using testing::Agent;

AgentResult Tree(const std::string& name, const std::string& method, int max_depth, int leaves,
                 double mean, int episodes = 100) {
  AgentResult a = Agent(name, name, mean, 1, episodes);
  a.method = method;
  a.max_depth = max_depth;
  a.n_leaves = leaves;
  return a;
}

EnvResults Env() {
  EnvResults e;
  e.env_id = "CartPole-v1";
  e.agents = {Agent("teacher", "PPO teacher", 500, 0), Tree("tree-d3", "bc", 3, 8, 498),
              Tree("tree-d1", "bc", 1, 2, 200), Tree("viper-tree-d2", "viper", 2, 4, 480),
              Tree("dagger-tree-d2", "dagger", 2, 3, 490)};
  AgentResult logreg = Agent("logreg", "logistic regression", 300, 1);
  logreg.method = "bc";
  e.agents.push_back(logreg);
  return e;
}

TEST(AgentSelectionTest, PaperAgentsAreTheTeacherAndBehaviourCloning) {
  const EnvResults e = Env();
  std::vector<std::string> names;
  for (const AgentResult* a : PaperAgents(e)) names.push_back(a->name);
  EXPECT_EQ(names, (std::vector<std::string>{"teacher", "tree-d3", "tree-d1", "logreg"}));
}

TEST(AgentSelectionTest, TreesAreSortedByDepthAndMethodsInFixedOrder) {
  const EnvResults e = Env();
  const std::vector<const AgentResult*> bc = TreesOf(e, "bc");
  ASSERT_EQ(bc.size(), 2u);
  EXPECT_EQ(bc[0]->name, "tree-d1");
  EXPECT_EQ(TreeMethods(e), (std::vector<std::string>{"bc", "dagger", "viper"}));
  EXPECT_EQ(MethodName("dagger"), "DAgger");
  EXPECT_EQ(MethodName("other"), "other");
}

TEST(AgentSelectionTest, SmallestSolvingPrefersFewerLeaves) {
  const EnvResults e = Env();
  ASSERT_NE(SmallestSolving(e, 475), nullptr);
  EXPECT_EQ(SmallestSolving(e, 475)->name, "dagger-tree-d2");  // 3 leaves
  EXPECT_EQ(SmallestSolving(e, 499), nullptr);
  EXPECT_EQ(BestTreeOfDepth(e, 2)->name, "dagger-tree-d2");
  EXPECT_EQ(BestTreeOfDepth(e, 4), nullptr);
}

TEST(AgentSelectionTest, ReturnTuningIsATreeMethod) {
  EnvResults e = Env();
  e.agents.push_back(Tree("tune-tree-d3", "tune", 3, 8, 499));
  e.agents.push_back(Tree("tune-tree-d1", "tune", 1, 2, 476));
  EXPECT_EQ(TreeMethods(e), (std::vector<std::string>{"bc", "dagger", "viper", "tune"}));
  EXPECT_EQ(MethodName("tune"), "return tuning");
  const std::vector<const AgentResult*> tuned = TreesOf(e, "tune");
  ASSERT_EQ(tuned.size(), 2u);
  EXPECT_EQ(tuned[0]->name, "tune-tree-d1");
  // The tuned stump solves with 2 leaves: smaller than any imitation tree.
  ASSERT_NE(SmallestSolving(e, 475), nullptr);
  EXPECT_EQ(SmallestSolving(e, 475)->name, "tune-tree-d1");
  EXPECT_EQ(BestTreeOfDepth(e, 3)->name, "tune-tree-d3");
  // Compared with the behaviour-cloning tree of the same max depth, when there is one.
  ASSERT_NE(ImitationCounterpart(e, *tuned[0]), nullptr);
  EXPECT_EQ(ImitationCounterpart(e, *tuned[0])->name, "tree-d1");
  EXPECT_EQ(ImitationCounterpart(e, Tree("tune-tree-d2", "tune", 2, 4, 480)), nullptr);
}

TEST(AgentSelectionTest, EpisodeRangeSaysWhenAgentsDiffer) {
  EnvResults e = Env();
  EXPECT_EQ(EpisodesText(EpisodesOf(e.agents)), "100 episodes");
  e.agents[2].episodes = 3;
  const EpisodeRange range = EpisodesOf(e.agents);
  EXPECT_EQ(range.fewest, 3);
  EXPECT_EQ(range.most, 100);
  EXPECT_EQ(range.agents, 6);
  EXPECT_EQ(EpisodesText(range), "3 to 100 episodes (the count differs by agent)");
  EXPECT_EQ(EpisodesOf(std::vector<AgentResult>{}).agents, 0);
}

}  // namespace
}  // namespace xrl::report
