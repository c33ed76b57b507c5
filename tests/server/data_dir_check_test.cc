// xrld --check's verification of a data dir made by the real SQLite and artifact stores.
#include "server/data_dir_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "tests/server/job_records.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

class DataDirCheckTest : public testing::JobTest {
 protected:
  void SetUp() override {
    JobTest::SetUp();
    fs::permissions(dir_, fs::perms(0700));
    fs::permissions(dir_ / "artifacts", fs::perms(0700));
    fs::permissions(DbPath(), fs::perms(0600));
  }
  // A SUCCEEDED job of `kind` with `artifact` (none when empty), as the manager stores it.
  std::string AddSucceeded(const std::string& kind, const std::string& artifact) {
    const std::optional<std::string> bytes =
        artifact.empty() ? std::nullopt : std::optional<std::string>(artifact);
    absl::StatusOr<JobRecord> stored = store_->Insert(NewJob(kind, v1::SUCCEEDED), {}, 0, bytes);
    EXPECT_TRUE(stored.ok()) << stored.status();
    if (bytes.has_value()) {
      fs::permissions(dir_ / "artifacts" / (stored->id + ".json"), fs::perms(0600));
      fs::permissions(dir_ / "artifacts" / (stored->id + ".sha256"), fs::perms(0600));
    }
    return stored.ok() ? stored->id : "";
  }
  // Every file under the data dir with its bytes, for "nothing changed".
  std::string Snapshot() const {
    std::ostringstream out;
    std::vector<fs::path> paths;
    for (const auto& entry : fs::recursive_directory_iterator(dir_)) paths.push_back(entry.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      out << p.string() << " " << static_cast<unsigned>(fs::status(p).permissions()) << "\n";
      if (fs::is_regular_file(p)) out << *util::ReadFile(p.string()) << "\n";
    }
    return out.str();
  }
  DataDirReport Check() {
    absl::StatusOr<DataDirReport> report = CheckDataDir(dir_.string());
    EXPECT_TRUE(report.ok()) << report.status();
    return report.ok() ? *report : DataDirReport{};
  }
};

TEST_F(DataDirCheckTest, ACleanDirHasNoProblemAndCountsWhatItVerified) {
  AddSucceeded("train", R"({"teacher": 1})");
  AddSucceeded("evaluate", "");  // evaluations store no artifact
  store_->Insert(NewJob("collect"), {}, 0, std::nullopt).IgnoreError();  // queued: none yet
  store_.reset();                                                        // xrld is stopped
  const std::string before = Snapshot();
  const DataDirReport report = Check();
  EXPECT_THAT(report.problems, ElementsAre());
  EXPECT_EQ(report.jobs, 3);
  EXPECT_EQ(report.artifacts, 1);
  EXPECT_EQ(Snapshot(), before);  // no -wal or -shm made, no byte or mode changed
}

TEST_F(DataDirCheckTest, NamesAMissingDigestALeftOverTemporaryFileAndWideModes) {
  const std::string id = AddSucceeded("collect", R"({"rows": []})");
  store_.reset();
  fs::remove(dir_ / "artifacts" / (id + ".sha256"));
  std::ofstream(dir_ / "artifacts" / (id + ".json.tmp.4242")) << "partial";
  fs::permissions(dir_ / "artifacts" / (id + ".json.tmp.4242"), fs::perms(0600));
  fs::permissions(dir_, fs::perms(0755));
  fs::permissions(dir_ / "artifacts" / (id + ".json"), fs::perms(0640));
  const std::string before = Snapshot();
  const DataDirReport report = Check();
  ASSERT_EQ(report.problems.size(), 4u) << ::testing::PrintToString(report.problems);
  EXPECT_THAT(report.problems[0], HasSubstr("mode 0755 is wider than 0700 (chmod 700"));
  EXPECT_THAT(report.problems[1],
              HasSubstr(absl::StrCat("job ", id, " (collect, SUCCEEDED): no recorded SHA-256")));
  EXPECT_THAT(report.problems[2], HasSubstr(absl::StrCat(id, ".json: mode 0640 is wider")));
  EXPECT_THAT(report.problems[3],
              HasSubstr(absl::StrCat(id, ".json.tmp.4242: not an artifact or digest")));
  EXPECT_EQ(Snapshot(), before);
}

// Issue 25 "also open": --check skipped scratch/ (report pages and downloads pass through it).
TEST_F(DataDirCheckTest, NamesWideModesAndStrangersInScratch) {
  const fs::path run = dir_ / "scratch" / "run-12345";
  fs::create_directories(run / "report-j1");
  fs::permissions(dir_ / "scratch", fs::perms(0700));
  fs::permissions(run, fs::perms(0700));
  fs::permissions(run / "report-j1", fs::perms(0755));
  std::ofstream(run / "report-j1" / "page.html") << "x";
  fs::permissions(run / "report-j1" / "page.html", fs::perms(0644));
  std::ofstream(dir_ / "scratch" / "stray.txt") << "x";
  fs::permissions(dir_ / "scratch" / "stray.txt", fs::perms(0600));
  for (const char* side : {"jobs.db-wal", "jobs.db-shm"}) {
    if (fs::exists(dir_ / side)) fs::permissions(dir_ / side, fs::perms(0600));
  }
  const std::string before = Snapshot();
  const DataDirReport report = Check();
  EXPECT_THAT(
      report.problems,
      ::testing::UnorderedElementsAre(
          HasSubstr((run / "report-j1").string() + ": mode 0755 is wider than 0700"),
          HasSubstr((run / "report-j1" / "page.html").string() + ": mode 0644 is wider than 0600"),
          HasSubstr("stray.txt: not a run-<pid> scratch directory")));
  EXPECT_EQ(Snapshot(), before);  // nothing changed
}

TEST_F(DataDirCheckTest, ADatabaseThatIsNotOneIsAProblemNotACrash) {
  store_.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(DbPath() + suffix);
  std::ofstream(DbPath()) << "not a database";
  fs::permissions(DbPath(), fs::perms(0600));
  const DataDirReport report = Check();
  ASSERT_EQ(report.problems.size(), 1u) << ::testing::PrintToString(report.problems);
  EXPECT_THAT(report.problems[0], HasSubstr("jobs.db"));
  EXPECT_EQ(CheckDataDir((dir_ / "none").string()).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace xrl::server
