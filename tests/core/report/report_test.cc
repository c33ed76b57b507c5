#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "absl/strings/str_split.h"
#include "core/data/dataset_io.h"
#include "core/explain/tree_export.h"
#include "core/report/charts.h"
#include "core/report/html.h"
#include "core/report/report_builder.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"
#include "tests/testdata_path.h"

namespace xrl::report {
namespace {

TEST(ChartsTest, ScriptsQuoteLabelsAndCoverEveryValue) {
  EXPECT_EQ(GnuplotQuote("a \"b\" \\c"), "\"a \\\"b\\\" \\\\c\"");
  BarChart chart;
  chart.title = "MountainCar-v0";
  chart.categories = {"PPO teacher", "tree d1"};
  chart.values = {-101.5, -120.0};
  chart.errors = {4.0, 10.0};
  chart.reference = -110.0;
  chart.reference_label = "solved: -110";
  const std::string script = GnuplotScript(chart, "/tmp/a.svg", "/tmp/a.png");
  EXPECT_NE(script.find("\"PPO teacher\" -101.5 4.0 "), std::string::npos) << script;
  EXPECT_NE(script.find("set output \"/tmp/a.svg\""), std::string::npos);
  EXPECT_NE(script.find("set output \"/tmp/a.png\""), std::string::npos);
  // All negative: the range runs from below the lowest bar minus its error bar up to zero.
  EXPECT_NE(script.find("set yrange [-140.4:0.0]"), std::string::npos) << script;
  EXPECT_NE(script.find("first -110.0 to graph 1"), std::string::npos);

  GroupedBarChart grouped;
  grouped.categories = {"x", "y"};
  grouped.series = {"left", "right"};
  grouped.values = {{1.0, -2.0}, {0.5, 3.0}};
  const std::string g = GnuplotScript(grouped, "g.svg", "g.png");
  EXPECT_NE(g.find("\"x\" 1.0 0.5\n\"y\" -2.0 3.0\n"), std::string::npos) << g;
  EXPECT_NE(g.find("for [i=2:3]"), std::string::npos);
}

TEST(HtmlTest, EscapesMarkup) {
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  const std::string table = HtmlTable({"a", "b"}, {{"1", "2"}}, {false, true});
  EXPECT_NE(table.find("<th class=\"num\">b</th>"), std::string::npos);
  EXPECT_NE(table.find("<td class=\"num\">2</td>"), std::string::npos);
}

AgentResult Agent(const std::string& name, const std::string& label, double mean, double std) {
  AgentResult a;
  a.name = name;
  a.label = label;
  a.episodes = 100;
  a.mean_return = mean;
  a.std_return = std;
  return a;
}

// A small report on the reference CartPole dataset: trees of depth 1 and 3 and a logreg.
ReportInput CartPoleInput() {
  auto d =
      data::ReadCsv(xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"), "CartPole-v1");
  ReportInput input;
  input.command = "xrlctl pipeline --env CartPole-v1";
  input.seed = 7;
  input.wall_seconds = 1.5;
  EnvResults e;
  e.env_id = "CartPole-v1";
  e.teacher_timesteps = 100000;
  e.dataset_rows = static_cast<int64_t>(d->size());
  AgentResult teacher = Agent("teacher", "PPO teacher", 500, 0);
  teacher.min_return = teacher.max_return = 500;
  teacher.fit_seconds = 1.2;
  e.agents.push_back(teacher);
  for (int depth : {1, 3}) {
    students::CartOptions options;
    options.max_depth = depth;
    const students::DecisionTree tree = *students::FitCart(*d, options);
    e.tree_rules["tree-d" + std::to_string(depth)] = explain::TreeRulesJson(tree);
    AgentResult a = Agent("tree-d" + std::to_string(depth), "tree d" + std::to_string(depth),
                          depth == 1 ? 200.5 : 498.0, 20);
    a.method = "bc";
    a.fidelity = 0.9;
    a.train_accuracy = 0.95;
    a.n_leaves = tree.num_leaves();
    a.depth = tree.depth();
    a.max_depth = depth;
    a.fit_seconds = 0.001;
    e.agents.push_back(a);
  }
  e.logreg = students::FitLogisticRegression(*d, {})->ToJson();
  AgentResult logreg = Agent("logreg", "logistic regression", 300, 150);
  logreg.method = "bc";
  logreg.fidelity = 0.8;
  e.agents.push_back(logreg);
  input.envs.push_back(std::move(e));
  return input;
}

TEST(ReportInputTest, JsonRoundTripAndCsv) {
  const ReportInput input = CartPoleInput();
  const nlohmann::json j = ToJson(input);
  absl::StatusOr<ReportInput> back = ReportInputFromJson(nlohmann::json::parse(j.dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ToJson(*back), j);
  EXPECT_EQ(back->envs[0].Find("tree-d3")->n_leaves, 8);
  EXPECT_FALSE(back->envs[0].Find("teacher")->fidelity.has_value());

  const std::string csv = ResultsCsv(input);
  const std::vector<std::string> lines = absl::StrSplit(csv, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 5u);  // header + 4 agents
  EXPECT_EQ(lines[0].substr(0, 25), "env_id,agent,label,method");
  EXPECT_EQ(lines[3].rfind("CartPole-v1,tree-d3,\"tree d3\",bc,100,498.0,20.0,", 0), 0u)
      << lines[3];
  EXPECT_FALSE(ReportInputFromJson({{"format", "other"}}).ok());
}

TEST(ReportBuilderTest, RendersEveryFigureWithGnuplotAndGraphviz) {
  const ReportInput input = CartPoleInput();
  absl::StatusOr<std::vector<ReportFile>> files = BuildReport(input);
  ASSERT_TRUE(files.ok()) << files.status();
  std::map<std::string, std::string> by_path;
  for (const ReportFile& f : *files) by_path[f.path] = f.content;
  ASSERT_EQ(files->front().path, "index.html");
  for (const char* path :
       {"figures/cartpole-v1-returns.svg", "figures/cartpole-v1-returns.png",
        "figures/cartpole-v1-importances-d3.svg", "figures/cartpole-v1-importances-d3.png",
        "figures/cartpole-v1-logreg-weights.svg", "figures/cartpole-v1-logreg-weights.png",
        "figures/cartpole-v1-tree-d3.svg", "figures/cartpole-v1-tree-d3.png",
        "figures/cartpole-v1-tree-d1.svg", "figures/cartpole-v1-tree-d3.dot",
        "figures/cartpole-v1-returns.gp", "rules/cartpole-v1-tree-d1.json",
        "rules/cartpole-v1-tree-d3.txt", "results.json", "results.csv"}) {
    ASSERT_TRUE(by_path.contains(path)) << path;
    EXPECT_GT(by_path[path].size(), 100u) << path;
  }
  const std::string& svg = by_path["figures/cartpole-v1-returns.svg"];
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("solved: 475"), std::string::npos);
  EXPECT_NE(svg.find("logistic regression"), std::string::npos);
  EXPECT_EQ(by_path["figures/cartpole-v1-returns.png"].substr(1, 3), "PNG");
  EXPECT_NE(by_path["figures/cartpole-v1-tree-d3.svg"].find("Pole Angular Velocity"),
            std::string::npos);
  EXPECT_NE(by_path["rules/cartpole-v1-tree-d3.txt"].find("|--- Pole Angular Velocity <="),
            std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(by_path["results.json"]), ToJson(input));

  const std::string& html = by_path["index.html"];
  for (const char* id : {"fig-cartpole-v1-returns", "fig-cartpole-v1-importances",
                         "fig-cartpole-v1-tree-d3", "fig-cartpole-v1-logreg-weights"}) {
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_NE(html.find("src=\"data:image/svg+xml;base64,"), std::string::npos);
  EXPECT_NE(html.find("xrlctl pipeline --env CartPole-v1"), std::string::npos);
  EXPECT_NE(html.find("the paper's Figure 3"), std::string::npos);
  EXPECT_EQ(html.find("src=\"figures/"), std::string::npos) << "figures must be inline";
  // Against the reference pipeline (ours / Stable-Baselines3 + scikit-learn) and the targets.
  EXPECT_NE(html.find("Against the reference pipeline"), std::string::npos);
  EXPECT_NE(html.find("500.0 / 500.0"), std::string::npos);  // teachers
  EXPECT_NE(html.find("498.0 / 499.5"), std::string::npos);  // depth-3 trees
  EXPECT_NE(html.find("0.4% below the teacher; within 5%, within 2%"), std::string::npos);

  // The same input gives the same bytes.
  absl::StatusOr<std::vector<ReportFile>> again = BuildReport(input);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->size(), files->size());
  for (size_t i = 0; i < files->size(); ++i) {
    EXPECT_EQ((*again)[i].content, (*files)[i].content) << (*files)[i].path;
  }
}

TEST(ReportBuilderTest, MissingRendererAndBadInputAreClearErrors) {
  ReportOptions options;
  options.gnuplot = "xrl-no-such-gnuplot";
  absl::Status s = BuildReport(CartPoleInput(), options).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("gnuplot-nox"), std::string::npos) << s;

  ReportInput bad = CartPoleInput();
  bad.envs[0].env_id = "Pong-v5";
  EXPECT_EQ(BuildReport(bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = CartPoleInput();
  bad.envs[0].tree_rules["tree-d3"] = {{"format", "nonsense"}};
  EXPECT_EQ(BuildReport(bad).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace xrl::report
