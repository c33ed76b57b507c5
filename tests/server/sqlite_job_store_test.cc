// The embedded job store on a real SQLite file in a temp directory.
#include "server/sqlite_job_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <set>
#include <thread>

#include "tests/server/job_records.h"
#include "tests/server/job_store_conformance.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectSameRecord;
using ::testing::HasSubstr;
using testing::JobStoreConformanceTest;
using testing::ProtoEquals;

// Runs `sql` on the database file directly (another program, or an older or newer xrld).
void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << (error != nullptr ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

class SqliteJobStoreTest : public testing::JobTest {
 protected:
  // Inserts `job` (no references, no queue limit) and returns it as stored.
  JobRecord Insert(const JobRecord& job, const std::vector<std::string>& refs = {},
                   const std::optional<std::string>& artifact = std::nullopt) {
    absl::StatusOr<JobRecord> stored = store_->Insert(job, refs, 0, artifact);
    EXPECT_TRUE(stored.ok()) << stored.status();
    return stored.ok() ? *stored : JobRecord{};
  }
  // Claims the next job of `kinds`, which must exist.
  JobRecord Claim(const std::vector<std::string>& kinds = {"train"}) {
    absl::StatusOr<std::optional<JobRecord>> claimed = store_->ClaimNext(kinds, "test-owner");
    EXPECT_TRUE(claimed.ok()) << claimed.status();
    if (!claimed.ok() || !claimed->has_value()) {
      ADD_FAILURE() << "nothing to claim";
      return {};
    }
    return **claimed;
  }
  JobRecord Stored(const std::string& id, bool full = true) {
    absl::StatusOr<JobRecord> job = store_->Get(id, full);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : JobRecord{};
  }
  size_t Count() {
    JobFilter all;
    all.limit = 1000;
    return store_->List(all)->jobs.size();
  }
};

TEST(JobRecordTest, IdsHaveOneFormThatCannotNameAPath) {
  for (int i = 0; i < 100; ++i) {
    const std::string id = NewJobId();
    EXPECT_TRUE(ValidateJobId(id).ok()) << id;
  }
  EXPECT_NE(NewJobId(), NewJobId());
  EXPECT_TRUE(ValidateJobId("j0123456789abcdef").ok());
  for (const char* bad : {"", "j0123456789ABCDEF", "../j0123456789abc", "j0123456789abcde",
                          "j0123456789abcdef0", "k0123456789abcdef", "j0123456789abcde/"}) {
    EXPECT_EQ(ValidateJobId(bad).code(), absl::StatusCode::kInvalidArgument) << bad;
  }
}

// A fresh SQLite store in a temp directory, for the conformance suite.
class SqliteHarness final : public testing::JobStoreHarness {
 public:
  SqliteHarness() : dir_(xrl::testing::MakeTempDir("xrl_sqlite_conformance_")) {
    std::filesystem::create_directory(dir_ / "artifacts");
    artifacts_ = std::make_unique<LocalArtifactStore>((dir_ / "artifacts").string());
    Reopen();
  }
  ~SqliteHarness() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  JobStore* store() override { return store_.get(); }
  const ArtifactStore* artifacts() override { return artifacts_.get(); }
  void Reopen() override {
    store_.reset();
    absl::StatusOr<std::unique_ptr<SqliteJobStore>> store =
        SqliteJobStore::Open((dir_ / "jobs.db").string(), artifacts_.get());
    EXPECT_TRUE(store.ok()) << store.status();
    if (store.ok()) store_ = *std::move(store);
  }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<LocalArtifactStore> artifacts_;
  std::unique_ptr<SqliteJobStore> store_;
};

INSTANTIATE_TEST_SUITE_P(
    Sqlite, JobStoreConformanceTest,
    ::testing::Values(testing::JobStoreKind{
        "Sqlite", [] { return std::unique_ptr<testing::JobStoreHarness>(new SqliteHarness); }}),
    testing::JobStoreKindName);

// A checkpoint whose bytes no longer match its digest is DATA_LOSS naming the job.
TEST_F(SqliteJobStoreTest, ADamagedCheckpointIsDataLossNamingItsJob) {
  const std::string id = Insert(NewJob("train")).id;
  const JobRecord run = Claim();
  ASSERT_TRUE(store_->SaveCheckpoint(id, run.lease_epoch, "two").ok());
  ExecSql(DbPath(), "UPDATE checkpoints SET data = x'74776f21';");
  absl::StatusOr<std::optional<std::string>> damaged = store_->LoadCheckpoint(id);
  EXPECT_EQ(damaged.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(damaged.status().message()), HasSubstr(id));
}

TEST_F(SqliteJobStoreTest, CancelCancelsAQueuedJobAndLeavesOthers) {
  const JobRecord queued = Insert(NewJob("train"));
  const JobRecord running_before = Insert(NewJob("collect"));
  const JobRecord running = Claim({"collect"});
  const JobRecord done = Insert(NewJob("train", v1::SUCCEEDED));

  const JobRecord cancelled = *store_->Cancel(queued.id);
  EXPECT_EQ(cancelled.state, v1::CANCELLED);
  EXPECT_EQ(cancelled.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_FALSE(cancelled.error.empty());
  EXPECT_GE(cancelled.end_time_ms, queued.create_time_ms);
  EXPECT_EQ(cancelled.version, queued.version + 1);
  ExpectSameRecord(Stored(queued.id), cancelled);
  // A cancelled job is never claimed.
  EXPECT_FALSE(store_->ClaimNext({"train"}, "test-owner")->has_value());

  ExpectSameRecord(*store_->Cancel(running.id), running);
  EXPECT_EQ(running_before.id, running.id);
  ExpectSameRecord(*store_->Cancel(done.id), Stored(done.id));
  EXPECT_EQ(Stored(done.id).state, v1::SUCCEEDED);
  // Cancelling twice changes nothing more.
  ExpectSameRecord(*store_->Cancel(queued.id), cancelled);
  EXPECT_EQ(store_->Cancel("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SqliteJobStoreTest, AFailedArtifactRemovalLeavesTheRecordInPlace) {
  const JobRecord teacher = Insert(NewJob("train", v1::SUCCEEDED), {}, "teacher");
  const JobRecord dataset = Insert(NewJob("collect", v1::SUCCEEDED), {teacher.id}, "rows");
  // A non-empty directory where the artifact file is cannot be removed.
  const std::string path = *artifacts_->PathFor(dataset.id);
  std::filesystem::remove(path);
  std::filesystem::create_directories(std::filesystem::path(path) / "in-the-way");
  const absl::Status s = store_->Delete(dataset.id);
  EXPECT_EQ(s.code(), absl::StatusCode::kInternal);
  EXPECT_THAT(std::string(s.message()), HasSubstr(path));
  ExpectSameRecord(Stored(dataset.id), dataset);
  // Its reference is still recorded: the teacher is still in use.
  EXPECT_EQ(store_->Delete(teacher.id).code(), absl::StatusCode::kFailedPrecondition);
  // And the delete works once the removal does.
  std::filesystem::remove_all(path);
  EXPECT_TRUE(store_->Delete(dataset.id).ok());
  EXPECT_TRUE(store_->Delete(teacher.id).ok());
}

// Issue 15: one bad row (invalid bytes, an unknown state) stopped xrld from starting at all.
TEST_F(SqliteJobStoreTest, ADamagedRowIsQuarantinedAndTheRestIsServed) {
  const JobRecord done = Insert(NewJob("train", v1::SUCCEEDED));
  const JobRecord queued = Insert(NewJob("train"));
  const JobRecord odd_state = Insert(NewJob("collect"));
  const JobRecord fine = Insert(NewJob("evaluate"));
  store_.reset();
  ExecSql(DbPath(), "UPDATE jobs SET result = x'ffffffff' WHERE id = '" + done.id + "';");
  ExecSql(DbPath(), "UPDATE jobs SET spec = x'0a03ffffff' WHERE id = '" + queued.id + "';");
  ExecSql(DbPath(), "UPDATE jobs SET state = 99 WHERE id = '" + odd_state.id + "';");
  OpenStore();
  ASSERT_NE(store_, nullptr);
  for (const std::string& id : {done.id, queued.id, odd_state.id}) {
    absl::StatusOr<JobRecord> job = store_->Get(id, /*full=*/true);
    ASSERT_TRUE(job.ok()) << job.status();
    EXPECT_EQ(job->state, v1::FAILED) << id;
    EXPECT_EQ(job->error_code, static_cast<int>(absl::StatusCode::kDataLoss)) << id;
    EXPECT_NE(job->error.find("quarantined"), std::string::npos) << job->error;
  }
  EXPECT_NE(store_->Get(odd_state.id, false)->error.find("unknown state 99"), std::string::npos);
  // The basic view of the finished job does not read the damaged result.
  EXPECT_EQ(store_->Get(done.id, /*full=*/false)->state, v1::SUCCEEDED);
  // Listing works, and only the intact job is ever claimed.
  JobFilter all;
  all.limit = 10;
  absl::StatusOr<JobPage> page = store_->List(all);
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_EQ(page->jobs.size(), 4u);
  EXPECT_EQ(Claim({"train", "collect", "evaluate"}).id, fine.id);
  EXPECT_FALSE(store_->ClaimNext({"train", "collect", "evaluate"}, "o")->has_value());
}

TEST_F(SqliteJobStoreTest, AnOldSchemaDatabaseIsRefused) {
  store_.reset();
  const std::string path = (dir_ / "old.db").string();
  ExecSql(path,
          "CREATE TABLE jobs (id TEXT PRIMARY KEY, seq INTEGER NOT NULL, record TEXT NOT NULL);"
          "INSERT INTO jobs VALUES ('j0123456789abcdef', 1, '{}');");
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> old =
      SqliteJobStore::Open(path, artifacts_.get());
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(old.status().message()), HasSubstr(path));
  EXPECT_THAT(std::string(old.status().message()), HasSubstr("schema 1"));
}

TEST_F(SqliteJobStoreTest, ANewerSchemaDatabaseIsRefused) {
  const JobRecord job = Insert(NewJob("train"));
  store_.reset();
  ExecSql(DbPath(), "UPDATE schema_version SET version = " +
                        std::to_string(SqliteJobStore::kSchemaVersion + 1) + ";");
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> newer =
      SqliteJobStore::Open(DbPath(), artifacts_.get());
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(newer.status().message()), HasSubstr("upgrade xrld"));
  // Back to this version, the data is all there.
  ExecSql(DbPath(), "UPDATE schema_version SET version = " +
                        std::to_string(SqliteJobStore::kSchemaVersion) + ";");
  OpenStore();
  ExpectSameRecord(Stored(job.id), job);
}

TEST_F(SqliteJobStoreTest, AnUnopenablePathIsAnError) {
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> store =
      SqliteJobStore::Open((dir_ / "missing" / "dir" / "jobs.db").string(), artifacts_.get());
  ASSERT_FALSE(store.ok());
  EXPECT_THAT(std::string(store.status().message()), HasSubstr("cannot open job database"));
}

// Issue 25 item 3: a cancel of a RUNNING job answered OK, then SIGKILL and restart ran the job
// again. The request is stored with the job; the restart ends the job CANCELLED.
TEST_F(SqliteJobStoreTest, ACancelOfARunningJobSurvivesACrashAndEndsItCancelledAtRestart) {
  const JobRecord asked = Insert(NewJob("train"));
  const JobRecord other = Insert(NewJob("train"));
  const JobRecord run = Claim();
  ASSERT_TRUE(store_->SaveCheckpoint(run.id, run.lease_epoch, "half a training").ok());
  Claim();
  EXPECT_EQ(store_->Cancel(asked.id)->state, v1::RUNNING);  // the run stops it, if it lives
  EXPECT_TRUE(*store_->Renew(asked.id, run.lease_epoch));   // and its renewal says so

  store_.reset();  // the process dies with both runs unfinished
  OpenStore();
  ASSERT_NE(store_, nullptr);
  EXPECT_EQ(*store_->RequeueRunning(), 1);  // only `other` runs again
  const JobRecord cancelled = Stored(asked.id);
  EXPECT_EQ(cancelled.state, v1::CANCELLED);
  EXPECT_EQ(cancelled.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_THAT(cancelled.error, HasSubstr("cancelled while running"));
  EXPECT_GE(cancelled.end_time_ms, run.start_time_ms);
  EXPECT_FALSE(store_->LoadCheckpoint(asked.id)->has_value());  // goes with the end
  EXPECT_EQ(Stored(other.id).state, v1::QUEUED);
  EXPECT_EQ(Claim().id, other.id);
  EXPECT_FALSE(store_->ClaimNext({"train"}, "test-owner")->has_value());
}

// A request that came too late (the run finished anyway) goes with the job's end.
TEST_F(SqliteJobStoreTest, ACancelRequestGoesWithTheRunsFinish) {
  const JobRecord job = Insert(NewJob("train"));
  JobRecord run = Claim();
  ASSERT_EQ(store_->Cancel(job.id)->state, v1::RUNNING);
  run.state = v1::SUCCEEDED;
  run.end_time_ms = NowMs();
  ++run.version;
  ASSERT_TRUE(store_->Finish(run, run.lease_epoch, std::nullopt).ok());
  EXPECT_EQ(*store_->RequeueRunning(), 0);
  EXPECT_EQ(Stored(job.id).state, v1::SUCCEEDED);
}

// Issue 25 item 9: deleting a SUCCEEDED child of a running pipeline answered OK, and the pipeline
// then failed ("child job ... is gone").
TEST_F(SqliteJobStoreTest, AChildOfAnUnfinishedPipelineCannotBeDeleted) {
  const JobRecord pipeline = Insert(NewJob("pipeline"));
  JobRecord run = Claim({"pipeline"});
  const JobRecord child = Insert(NewJob("train", v1::SUCCEEDED, pipeline.id));
  const absl::Status refused = store_->Delete(child.id);
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("child of pipeline " + pipeline.id));
  EXPECT_THAT(std::string(refused.message()), HasSubstr("RUNNING"));
  EXPECT_EQ(Stored(child.id).state, v1::SUCCEEDED);
  run.state = v1::FAILED;
  run.error = "stopped";
  ++run.version;
  ASSERT_TRUE(store_->Finish(run, run.lease_epoch, std::nullopt).ok());
  EXPECT_TRUE(store_->Delete(child.id).ok());  // once the pipeline has ended
}

// Issue 25 item 9: SubmitJob on a full disk answered INTERNAL "database or disk is full" where the
// README promises RESOURCE_EXHAUSTED. The full disk is a file size limit (RLIMIT_FSIZE, SIGXFSZ
// ignored, so writes past it fail with EFBIG) in a child process with a store of its own.
TEST_F(SqliteJobStoreTest, AFullDiskIsResourceExhausted) {
  const std::string path = (dir_ / "full.db").string();
  int report[2];
  ASSERT_EQ(pipe(report), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    absl::StatusOr<std::unique_ptr<SqliteJobStore>> store = SqliteJobStore::Open(path, nullptr);
    std::string out = store.ok() ? "" : "open: " + store.status().ToString();
    const rlimit limit{512 << 10, 512 << 10};
    if (out.empty() && setrlimit(RLIMIT_FSIZE, &limit) != 0) out = "setrlimit failed";
    for (int i = 0; out.empty() && i < 1000; ++i) {
      absl::StatusOr<JobRecord> job = (*store)->Insert(BigJob(2000), {}, 0, std::nullopt);
      if (!job.ok()) {
        out = absl::StrCat(static_cast<int>(job.status().code()), " ", job.status().message());
      }
    }
    (void)!write(report[1], out.data(), out.size());
    _exit(0);
  }
  close(report[1]);
  std::string got;
  char buf[512];
  for (ssize_t n; (n = read(report[0], buf, sizeof(buf))) > 0;) got.append(buf, n);
  close(report[0]);
  waitpid(child, nullptr, 0);
  EXPECT_THAT(got, ::testing::StartsWith(
                       absl::StrCat(static_cast<int>(absl::StatusCode::kResourceExhausted), " ")));
  EXPECT_THAT(got, HasSubstr("no space left for the job database"));
}

}  // namespace
}  // namespace xrl::server
