#include "client/report_bundle.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/util/base64.h"
#include "tests/client/temp_dir.h"

namespace xrl::client {
namespace {

namespace fs = std::filesystem;

std::string Bundle(const std::vector<std::pair<std::string, std::string>>& files) {
  nlohmann::json j = {{"format", "xrl.report_bundle"}, {"files", nlohmann::json::array()}};
  for (const auto& [path, bytes] : files) {
    j["files"].push_back({{"path", path}, {"base64", util::Base64Encode(bytes)}});
  }
  return j.dump();
}

bool IsEmptyOrMissing(const fs::path& dir) { return !fs::exists(dir) || fs::is_empty(dir); }

TEST(ReportBundleTest, WritesEveryFileUnderTheDirectory) {
  TempDir tmp;
  const fs::path out = tmp.path() / "report";
  absl::StatusOr<std::vector<std::string>> written = WriteReportBundle(
      Bundle({{"index.html", "<html>"}, {"figures/a.svg", "<svg/>"}, {"rules/t-d1.txt", "x"}}),
      out.string());
  ASSERT_TRUE(written.ok()) << written.status();
  EXPECT_EQ(*written, (std::vector<std::string>{"index.html", "figures/a.svg", "rules/t-d1.txt"}));
  EXPECT_EQ(Slurp(out / "index.html"), "<html>");
  EXPECT_EQ(Slurp(out / "figures/a.svg"), "<svg/>");
  EXPECT_EQ(Slurp(out / "rules/t-d1.txt"), "x");
  // No temporary file is left beside them.
  int entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 3);
}

TEST(ReportBundleTest, RefusesAnEarlierDownloadUnlessOverwrite) {
  TempDir tmp;
  ASSERT_TRUE(WriteReportBundle(Bundle({{"index.html", "old"}, {"figures/old.svg", "o"}}),
                                tmp.path().string())
                  .ok());
  const absl::StatusOr<std::vector<std::string>> again =
      WriteReportBundle(Bundle({{"index.html", "new"}}), tmp.path().string());
  ASSERT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("--overwrite"), std::string::npos) << again.status();
  EXPECT_EQ(Slurp(tmp.path() / "index.html"), "old");
}

TEST(ReportBundleTest, OverwriteReplacesTheFolderWhole) {
  TempDir tmp;
  ASSERT_TRUE(WriteReportBundle(Bundle({{"index.html", "old"}, {"figures/old.svg", "o"}}),
                                tmp.path().string())
                  .ok());
  ASSERT_TRUE(
      WriteReportBundle(Bundle({{"index.html", "new"}}), tmp.path().string(), /*overwrite=*/true)
          .ok());
  EXPECT_EQ(Slurp(tmp.path() / "index.html"), "new");
  // Nothing of the earlier report is left beside the new one.
  EXPECT_FALSE(fs::exists(tmp.path() / "figures"));
}

TEST(ReportBundleTest, OverwriteNeverEmptiesAFolderThatIsNotAReport) {
  TempDir tmp;
  { std::ofstream(tmp.path() / "thesis.tex") << "precious"; }
  const absl::StatusOr<std::vector<std::string>> written =
      WriteReportBundle(Bundle({{"index.html", "new"}}), tmp.path().string(), /*overwrite=*/true);
  ASSERT_EQ(written.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(Slurp(tmp.path() / "thesis.tex"), "precious");
  EXPECT_FALSE(fs::exists(tmp.path() / "index.html"));
}

TEST(ReportBundleTest, CheckReportDestinationAcceptsMissingAndEmptyFolders) {
  TempDir tmp;
  EXPECT_TRUE(CheckReportDestination((tmp.path() / "new").string(), false).ok());
  EXPECT_TRUE(CheckReportDestination(tmp.path().string(), false).ok());
  { std::ofstream(tmp.path() / "f") << "x"; }
  EXPECT_EQ(CheckReportDestination((tmp.path() / "f").string(), true).code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(ReportBundleTest, CheckBundlePathRefusesEscapesAndOddNames) {
  for (const std::string& path :
       std::vector<std::string>{"../x", "/abs", "a/./b", "", "./a", "a/..", "x/../y", "a//b", "a/",
                                ".", "..", "a b", "a\\b", "caf\xc3\xa9", std::string(1025, 'a')}) {
    EXPECT_EQ(CheckBundlePath(path).code(), absl::StatusCode::kInvalidArgument) << path;
  }
  for (const std::string& path :
       std::vector<std::string>{"index.html", "figures/cartpole-v1-tree-d3.svg", ".hidden", "a..b",
                                "rules/x_y-z.1.txt", std::string(1024, 'a')}) {
    EXPECT_TRUE(CheckBundlePath(path).ok()) << path;
  }
}

TEST(ReportBundleTest, AnUnsafePathWritesNothing) {
  for (const std::string bad : {"../x", "/abs", "a/./b", ""}) {
    TempDir tmp;
    const fs::path out = tmp.path() / "report";
    absl::StatusOr<std::vector<std::string>> written =
        WriteReportBundle(Bundle({{"index.html", "ok"}, {bad, "evil"}}), out.string());
    EXPECT_EQ(written.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(written.status().message().find("unsafe path"), std::string::npos) << bad;
    EXPECT_TRUE(IsEmptyOrMissing(out)) << bad;
    EXPECT_FALSE(fs::exists(tmp.path() / "x")) << bad;
  }
}

TEST(ReportBundleTest, RefusesToWriteThroughASymlinkedDirectory) {
  TempDir tmp;
  const fs::path out = tmp.path() / "report";
  const fs::path elsewhere = tmp.path() / "elsewhere";
  fs::create_directories(out);
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, out / "figures");
  absl::StatusOr<std::vector<std::string>> written =
      WriteReportBundle(Bundle({{"index.html", "ok"}, {"figures/a.svg", "evil"}}), out.string());
  EXPECT_EQ(written.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(written.status().message().find("symlink"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(elsewhere));
  EXPECT_FALSE(fs::exists(out / "index.html")) << "nothing is written when one path is refused";
}

TEST(ReportBundleTest, RefusesToReplaceASymlinkedFile) {
  TempDir tmp;
  const fs::path out = tmp.path() / "report";
  fs::create_directories(out);
  const std::string target = tmp.Write("precious.txt", "keep me");
  fs::create_symlink(target, out / "index.html");
  absl::StatusOr<std::vector<std::string>> written =
      WriteReportBundle(Bundle({{"index.html", "evil"}}), out.string());
  EXPECT_EQ(written.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(Slurp(target), "keep me");
  EXPECT_TRUE(fs::is_symlink(out / "index.html"));
}

TEST(ReportBundleTest, RefusesADanglingSymlink) {
  TempDir tmp;
  const fs::path out = tmp.path() / "report";
  fs::create_directories(out);
  fs::create_symlink(tmp.path() / "not-yet", out / "index.html");
  EXPECT_EQ(WriteReportBundle(Bundle({{"index.html", "evil"}}), out.string()).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(fs::exists(tmp.path() / "not-yet"));
}

TEST(ReportBundleTest, TheOutputDirectoryItselfMayBeASymlink) {
  TempDir tmp;
  const fs::path real = tmp.path() / "real";
  fs::create_directories(real);
  fs::create_directory_symlink(real, tmp.path() / "link");
  ASSERT_TRUE(
      WriteReportBundle(Bundle({{"index.html", "ok"}}), (tmp.path() / "link").string()).ok());
  EXPECT_EQ(Slurp(real / "index.html"), "ok");
}

TEST(ReportBundleTest, RefusesDuplicatesAndFileDirectoryClashes) {
  TempDir tmp;
  EXPECT_EQ(WriteReportBundle(Bundle({{"a.txt", "1"}, {"a.txt", "2"}}), tmp.path().string())
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      WriteReportBundle(Bundle({{"a", "1"}, {"a/b", "2"}}), tmp.path().string()).status().code(),
      absl::StatusCode::kInvalidArgument);
  fs::create_directories(tmp.path() / "dir");
  EXPECT_EQ(WriteReportBundle(Bundle({{"dir", "1"}}), tmp.path().string()).status().code(),
            absl::StatusCode::kFailedPrecondition);
  tmp.Write("file", "x");
  EXPECT_EQ(WriteReportBundle(Bundle({{"file/b", "1"}}), tmp.path().string()).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(Slurp(tmp.path() / "file"), "x");
}

TEST(ReportBundleTest, RefusesWhatIsNotABundle) {
  TempDir tmp;
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  for (const std::string& text : std::vector<std::string>{
           std::string("not json"), std::string("[]"), std::string(R"({"files": []})"),
           std::string(R"({"format": "zip", "files": []})"),
           std::string(R"({"format": "xrl.report_bundle", "files": {}})"),
           std::string(R"({"format": "xrl.report_bundle", "files": [{"path": "a"}]})"),
           std::string(R"({"format": "xrl.report_bundle", "files": [{"path": 1, "base64": ""}]})"),
           std::string(
               R"({"format": "xrl.report_bundle", "files": [{"path": "a", "base64": "!"}]})"),
           deep}) {
    EXPECT_EQ(WriteReportBundle(text, tmp.path().string()).status().code(),
              absl::StatusCode::kInvalidArgument)
        << text.substr(0, 80);
  }
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

}  // namespace
}  // namespace xrl::client
