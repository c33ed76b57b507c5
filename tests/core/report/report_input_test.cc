#include "core/report/report_input.h"

#include <gtest/gtest.h>

#include "absl/strings/str_split.h"
#include "core/explain/tree_export.h"
#include "tests/core/report/report_fixtures.h"

namespace xrl::report {
namespace {

TEST(ReportInputTest, JsonExportsTheTypedModelsAsBefore) {
  const ReportInput input = testing::CartPoleInput();
  const nlohmann::json j = ToJson(input);
  EXPECT_EQ(j["format"], "xrl.pipeline_results");
  const nlohmann::json& e = j["envs"][0];
  ASSERT_EQ(e["tree_rules"].size(), 2u);
  EXPECT_EQ(e["tree_rules"]["tree-d3"], explain::TreeRulesJson(input.envs[0].trees.at("tree-d3")));
  EXPECT_EQ(e["logreg"], input.envs[0].logreg->ToJson());
  EXPECT_EQ(e["agents"][2]["n_leaves"], 8);
  EXPECT_TRUE(e["agents"][0]["fidelity"].is_null());

  ReportInput bare = input;
  bare.envs[0].logreg.reset();
  bare.envs[0].trees.clear();
  const nlohmann::json b = ToJson(bare.envs[0]);
  EXPECT_TRUE(b["logreg"].is_null());
  EXPECT_EQ(b["tree_rules"], nlohmann::json::object());
}

TEST(ReportInputTest, JsonNamesEachTunedTreesWinningStart) {
  ReportInput input = testing::CartPoleInput();
  EXPECT_FALSE(ToJson(input.envs[0]).contains("tune_start"));  // no tuned trees: bytes as before
  testing::AddTunedTrees(&input.envs[0]);
  input.envs[0].tune_start_kinds.emplace("tune-tree-d2", "exhaustive_grid");
  const nlohmann::json j = ToJson(input.envs[0]);
  ASSERT_TRUE(j.contains("tune_start"));
  EXPECT_EQ(j["tune_start"]["tune-tree-d1"],
            (nlohmann::json{{"kind", "imitation"}, {"start_search_return", 210.0}}));
  EXPECT_EQ(j["tune_start"]["tune-tree-d2"]["kind"], "exhaustive_grid");
  EXPECT_TRUE(j["tune_start"]["tune-tree-d2"]["start_search_return"].is_null());
}

TEST(ReportInputTest, CsvHasOneRowPerAgent) {
  const std::string csv = ResultsCsv(testing::CartPoleInput());
  const std::vector<std::string> lines = absl::StrSplit(csv, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 5u);  // header + 4 agents
  EXPECT_EQ(lines[0].substr(0, 25), "env_id,agent,label,method");
  EXPECT_EQ(lines[3].rfind("CartPole-v1,tree-d3,\"tree d3\",bc,100,498.0,20.0,", 0), 0u)
      << lines[3];
}

}  // namespace
}  // namespace xrl::report
