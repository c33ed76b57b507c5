// The whole report with the real renderers (gnuplot-nox and graphviz must be installed).
#include "core/report/report_builder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "core/explain/tree_export.h"
#include "tests/core/report/report_fixtures.h"
#include "tests/testdata_path.h"

namespace xrl::report {
namespace {

using testing::AddDaggerTrees;
using testing::AddTunedTrees;
using testing::CartPoleInput;

std::map<std::string, std::string> ByPath(const std::vector<ReportFile>& files) {
  std::map<std::string, std::string> by_path;
  for (const ReportFile& f : files) by_path[f.path] = f.content;
  return by_path;
}

// A scratch parent for one test, checked empty (every build removes its scratch dir) and removed.
class ScratchParent {
 public:
  ScratchParent() : path_(xrl::testing::MakeTempDir("xrl-report-test-")) {}
  ~ScratchParent() { std::filesystem::remove_all(path_); }
  std::string path() const { return path_.string(); }
  bool empty() const { return std::filesystem::is_empty(path_); }

 private:
  std::filesystem::path path_;
};

TEST(ReportBuilderTest, RendersEveryFigureWithGnuplotAndGraphviz) {
  ReportInput input = CartPoleInput();
  AddDaggerTrees(&input.envs[0]);
  ScratchParent scratch;
  ReportOptions options;
  options.tmp_dir = scratch.path();
  absl::StatusOr<std::vector<ReportFile>> files = BuildReport(input, options);
  ASSERT_TRUE(files.ok()) << files.status();
  EXPECT_TRUE(scratch.empty());

  // Exactly the planned files, in the planned order.
  std::vector<std::string> paths;
  for (const ReportFile& f : *files) paths.push_back(f.path);
  EXPECT_EQ(paths, ReportPaths(*PlanReport(input)));
  std::map<std::string, std::string> by_path = ByPath(*files);
  for (const std::string& path : paths) EXPECT_GT(by_path[path].size(), 100u) << path;

  const std::string& svg = by_path["figures/cartpole-v1-returns.svg"];
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("solved: 475"), std::string::npos);
  EXPECT_NE(svg.find("logistic regression"), std::string::npos);
  EXPECT_EQ(by_path["figures/cartpole-v1-returns.png"].substr(1, 3), "PNG");
  EXPECT_EQ(by_path["figures/cartpole-v1-dagger-tree-d1.png"].substr(1, 3), "PNG");
  EXPECT_NE(by_path["figures/cartpole-v1-tree-d3.svg"].find("Pole Angular Velocity"),
            std::string::npos);
  EXPECT_NE(by_path["figures/cartpole-v1-frontier.svg"].find("DAgger"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(by_path["results.json"]), ToJson(input));
  EXPECT_NE(by_path["index.html"].find("src=\"data:image/svg+xml;base64,"), std::string::npos);

  // The same input gives the same bytes.
  absl::StatusOr<std::vector<ReportFile>> again = BuildReport(input, options);
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->size(), files->size());
  for (size_t i = 0; i < files->size(); ++i) {
    EXPECT_EQ((*again)[i].path, (*files)[i].path);
    EXPECT_EQ((*again)[i].content, (*files)[i].content) << (*files)[i].path;
  }
}

TEST(ReportBuilderTest, DrawsTunedTreesBesideTheirStarts) {
  ReportInput input = CartPoleInput();
  AddTunedTrees(&input.envs[0]);
  ScratchParent scratch;
  ReportOptions options;
  options.tmp_dir = scratch.path();
  absl::StatusOr<std::vector<ReportFile>> files = BuildReport(input, options);
  ASSERT_TRUE(files.ok()) << files.status();
  EXPECT_TRUE(scratch.empty());
  std::vector<std::string> paths;
  for (const ReportFile& f : *files) paths.push_back(f.path);
  EXPECT_EQ(paths, ReportPaths(*PlanReport(input)));
  std::map<std::string, std::string> by_path = ByPath(*files);
  for (const std::string& path : paths) EXPECT_GT(by_path[path].size(), 100u) << path;

  for (const std::string base :
       {"figures/cartpole-v1-tune-tree-d1-start", "figures/cartpole-v1-tune-tree-d1"}) {
    EXPECT_NE(by_path[base + ".svg"].find("Pole Angular Velocity"), std::string::npos) << base;
    EXPECT_EQ(by_path[base + ".png"].substr(1, 3), "PNG") << base;
  }
  // The tuned threshold (0.1) and the start's (0) in their own pictures.
  EXPECT_NE(by_path["figures/cartpole-v1-tune-tree-d1.svg"].find("&lt;= 0.1"), std::string::npos);
  EXPECT_EQ(by_path["figures/cartpole-v1-tune-tree-d1-start.svg"].find("&lt;= 0.1"),
            std::string::npos);
  EXPECT_NE(by_path["figures/cartpole-v1-frontier.svg"].find("return tuning"), std::string::npos);
  EXPECT_EQ(by_path["rules/cartpole-v1-tune-tree-d1-start.json"],
            explain::TreeRulesJson(testing::CartPoleStump()).dump(2));
  EXPECT_NE(by_path["rules/cartpole-v1-tune-tree-d2-start.txt"].find("|--- "), std::string::npos);
  const nlohmann::json results = nlohmann::json::parse(by_path["results.json"]);
  EXPECT_EQ(results, ToJson(input));
  EXPECT_TRUE(results["envs"][0].contains("tune_start_rules"));
  const std::string& html = by_path["index.html"];
  EXPECT_NE(html.find("<h3>Return tuning</h3>"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"tune-pair\""), std::string::npos);
}

TEST(ReportBuilderTest, MissingRendererNamesItsPackage) {
  ScratchParent scratch;
  ReportOptions options;
  options.tmp_dir = scratch.path();
  options.gnuplot = "xrl-no-such-gnuplot";
  absl::Status s = BuildReport(CartPoleInput(), options).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("gnuplot-nox"), std::string::npos) << s;

  options.gnuplot = "gnuplot";
  options.dot = "xrl-no-such-dot";
  s = BuildReport(CartPoleInput(), options).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("graphviz"), std::string::npos) << s;
  EXPECT_TRUE(scratch.empty());
}

TEST(ReportBuilderTest, BadInputAndBadScratchAreErrorsNotExceptions) {
  ReportInput bad = CartPoleInput();
  bad.envs[0].env_id = "Pong-v5";
  EXPECT_EQ(BuildReport(bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = CartPoleInput();
  bad.command = "xrlctl \xc3";  // not UTF-8
  EXPECT_EQ(BuildReport(bad).status().code(), absl::StatusCode::kInvalidArgument);
  ReportOptions options;
  options.tmp_dir = "/nonexistent/xrl";
  EXPECT_EQ(BuildReport(CartPoleInput(), options).status().code(), absl::StatusCode::kInternal);
}

TEST(ReportBuilderTest, AlreadyCancelledBuildsNothing) {
  ScratchParent scratch;
  util::CancelToken cancel;
  cancel.Cancel();
  ReportOptions options;
  options.tmp_dir = scratch.path();
  options.cancel = &cancel;
  absl::StatusOr<std::vector<ReportFile>> files = BuildReport(CartPoleInput(), options);
  EXPECT_EQ(files.status().code(), absl::StatusCode::kCancelled) << files.status();
  EXPECT_TRUE(scratch.empty());
}

TEST(ReportBuilderTest, CancelDuringRenderingStopsAfterTheRunningRenderer) {
  // A gnuplot that takes 0.5 s: the cancel lands while it runs.
  ScratchParent scratch;
  const std::string slow = scratch.path() + "-slow-gnuplot";
  {
    std::ofstream script(slow);
    script << "#!/bin/sh\nsleep 0.5\nexec gnuplot \"$@\"\n";
  }
  std::filesystem::permissions(slow, std::filesystem::perms::owner_all);
  util::CancelToken cancel;
  ReportOptions options;
  options.tmp_dir = scratch.path();
  options.gnuplot = slow;
  options.cancel = &cancel;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    cancel.Cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<std::vector<ReportFile>> files = BuildReport(CartPoleInput(), options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  canceller.join();
  std::filesystem::remove(slow);
  EXPECT_EQ(files.status().code(), absl::StatusCode::kCancelled) << files.status();
  EXPECT_LT(seconds, 2.0);
  EXPECT_TRUE(scratch.empty());
}

}  // namespace
}  // namespace xrl::report
