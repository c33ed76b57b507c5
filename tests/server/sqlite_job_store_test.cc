// The embedded job store on a real SQLite file in a temp directory.
#include "server/sqlite_job_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <set>
#include <thread>

#include "tests/server/job_records.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using ::testing::HasSubstr;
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
  // Every field of two records.
  static void ExpectSameRecord(const JobRecord& a, const JobRecord& b) {
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_TRUE(ProtoEquals(a.spec, b.spec));
    EXPECT_EQ(a.state, b.state);
    EXPECT_EQ(a.progress, b.progress);
    EXPECT_TRUE(ProtoEquals(a.metrics, b.metrics));
    EXPECT_TRUE(ProtoEquals(a.result, b.result));
    EXPECT_EQ(a.error, b.error);
    EXPECT_EQ(a.error_code, b.error_code);
    EXPECT_EQ(a.sequence, b.sequence);
    EXPECT_EQ(a.create_time_ms, b.create_time_ms);
    EXPECT_EQ(a.start_time_ms, b.start_time_ms);
    EXPECT_EQ(a.end_time_ms, b.end_time_ms);
    EXPECT_EQ(a.version, b.version);
    EXPECT_EQ(a.lease_epoch, b.lease_epoch);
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

TEST_F(SqliteJobStoreTest, InsertAssignsIncreasingSequences) {
  std::vector<JobRecord> stored;
  for (const char* kind : {"train", "collect", "evaluate", "train"}) {
    stored.push_back(Insert(NewJob(kind)));
  }
  EXPECT_GE(stored[0].sequence, 1);
  for (size_t i = 1; i < stored.size(); ++i) {
    EXPECT_GT(stored[i].sequence, stored[i - 1].sequence);
  }
  // The returned record is the stored one.
  for (const JobRecord& job : stored) ExpectSameRecord(Stored(job.id), job);
  // A taken id is refused, and nothing changes.
  JobRecord twin = NewJob("train");
  twin.id = stored[1].id;
  EXPECT_EQ(store_->Insert(twin, {}, 0, std::nullopt).status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(Stored(stored[1].id).kind, "collect");
  EXPECT_EQ(Count(), 4u);
}

TEST_F(SqliteJobStoreTest, GetFullHasResultAndMetricsBasicHasNeither) {
  JobRecord done = NewJob("train", v1::SUCCEEDED, "j00000000000000aa", 3);
  done.start_time_ms = done.create_time_ms + 5;
  done.end_time_ms = done.create_time_ms + 9;
  done.version = 4;
  const JobRecord stored = Insert(done);
  const JobRecord full = Stored(done.id, /*full=*/true);
  ExpectSameRecord(full, stored);
  EXPECT_EQ(full.result.train().timesteps(), 300);
  EXPECT_EQ(full.metrics.train().timesteps(), 300);

  const JobRecord basic = Stored(done.id, /*full=*/false);
  EXPECT_EQ(basic.result.kind_case(), v1::JobResult::KIND_NOT_SET);
  EXPECT_EQ(basic.metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);
  // Everything else is there.
  JobRecord without = stored;
  without.result.Clear();
  without.metrics.Clear();
  ExpectSameRecord(basic, without);

  EXPECT_EQ(store_->Get("j0123456789abcdef", true).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SqliteJobStoreTest, ListFiltersByKindStateAndParent) {
  const std::string parent = Insert(NewJob("pipeline")).id;
  const std::string t1 = Insert(NewJob("train", v1::QUEUED, parent)).id;
  const std::string c1 = Insert(NewJob("collect", v1::QUEUED, parent)).id;
  const std::string t2 = Insert(NewJob("train", v1::SUCCEEDED)).id;
  const std::string t3 = Insert(NewJob("train", v1::FAILED, parent)).id;

  JobFilter filter;
  filter.kind = "train";
  EXPECT_EQ(Ids(*store_->List(filter)), (std::vector<std::string>{t1, t2, t3}));
  filter = {};
  filter.state = v1::QUEUED;
  EXPECT_EQ(Ids(*store_->List(filter)), (std::vector<std::string>{parent, t1, c1}));
  filter = {};
  filter.parent = parent;
  EXPECT_EQ(Ids(*store_->List(filter)), (std::vector<std::string>{t1, c1, t3}));
  filter.kind = "train";
  filter.state = v1::FAILED;
  EXPECT_EQ(Ids(*store_->List(filter)), (std::vector<std::string>{t3}));
  filter.kind = "evaluate";
  const JobPage none = *store_->List(filter);
  EXPECT_TRUE(none.jobs.empty());
  EXPECT_EQ(none.next_after, 0);
}

TEST_F(SqliteJobStoreTest, ListPagesPastOnePage) {
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(Insert(NewJob("train")).id);
  JobFilter filter;
  filter.limit = 2;
  std::vector<std::vector<std::string>> pages;
  do {
    const JobPage page = *store_->List(filter);
    ASSERT_FALSE(page.jobs.empty());
    pages.push_back(Ids(page));
    if (page.next_after != 0) {
      EXPECT_EQ(page.next_after, page.jobs.back().sequence);
    }
    filter.after_sequence = page.next_after;
  } while (filter.after_sequence != 0 && pages.size() < 10);
  EXPECT_EQ(pages,
            (std::vector<std::vector<std::string>>{{ids[0], ids[1]}, {ids[2], ids[3]}, {ids[4]}}));
  // A last page that is exactly full says no more follow.
  filter.after_sequence = Stored(ids[2]).sequence;
  const JobPage last = *store_->List(filter);
  EXPECT_EQ(Ids(last), (std::vector<std::string>{ids[3], ids[4]}));
  EXPECT_EQ(last.next_after, 0);
  // Past the end.
  filter.after_sequence = Stored(ids[4]).sequence;
  EXPECT_TRUE(store_->List(filter)->jobs.empty());
}

TEST_F(SqliteJobStoreTest, ByteCapEndsAPageEarlyButKeepsAtLeastOneJob) {
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(Insert(BigJob(2000)).id);  // ~40 KB of result each
  JobFilter filter;
  filter.full = true;
  filter.max_bytes = 1;  // smaller than any job
  std::vector<std::string> seen;
  int pages = 0;
  do {
    const JobPage page = *store_->List(filter);
    ASSERT_EQ(page.jobs.size(), 1u);
    EXPECT_EQ(page.jobs[0].result.train().curve_size(), 2000);
    seen.push_back(page.jobs[0].id);
    filter.after_sequence = page.next_after;
    ++pages;
  } while (filter.after_sequence != 0 && pages < 10);
  EXPECT_EQ(seen, ids);

  // A cap between one and two jobs' size: two per page in the full view. The basic view holds
  // no results, so the same cap fits all three.
  filter.after_sequence = 0;
  filter.max_bytes = BigJob(2000).result.ByteSizeLong() * 3 / 2;
  JobPage page = *store_->List(filter);
  EXPECT_EQ(Ids(page), (std::vector<std::string>{ids[0], ids[1]}));
  EXPECT_EQ(page.next_after, page.jobs.back().sequence);
  filter.full = false;
  page = *store_->List(filter);
  EXPECT_EQ(Ids(page), ids);
  EXPECT_EQ(page.next_after, 0);
}

TEST_F(SqliteJobStoreTest, ClaimsOldestQueuedOfTheGivenKinds) {
  const JobRecord done = Insert(NewJob("train", v1::SUCCEEDED));
  const JobRecord t1 = Insert(NewJob("train"));
  const JobRecord c1 = Insert(NewJob("collect"));
  const JobRecord t2 = Insert(NewJob("train"));
  const JobRecord p1 = Insert(NewJob("pipeline"));

  const JobRecord collect = Claim({"collect"});
  EXPECT_EQ(collect.id, c1.id);
  const JobRecord train = Claim({"evaluate", "train"});
  EXPECT_EQ(train.id, t1.id);  // the oldest queued one, not the finished one before it
  EXPECT_EQ(train.state, v1::RUNNING);
  EXPECT_GE(train.start_time_ms, t1.create_time_ms);
  EXPECT_EQ(train.lease_epoch, t1.lease_epoch + 1);
  EXPECT_GT(train.version, t1.version);
  ExpectSameRecord(Stored(t1.id), train);
  EXPECT_EQ(Claim({"train"}).id, t2.id);

  // Nothing of those kinds waits any more; the pipeline is never taken for them.
  for (const std::vector<std::string>& kinds :
       std::vector<std::vector<std::string>>{{"train"}, {"collect", "train"}, {}}) {
    absl::StatusOr<std::optional<JobRecord>> none = store_->ClaimNext(kinds, "test-owner");
    ASSERT_TRUE(none.ok()) << none.status();
    EXPECT_FALSE(none->has_value());
  }
  EXPECT_EQ(Stored(p1.id).state, v1::QUEUED);
  EXPECT_EQ(Stored(done.id).state, v1::SUCCEEDED);
  EXPECT_EQ(Claim({"pipeline"}).id, p1.id);
}

TEST_F(SqliteJobStoreTest, EveryClaimIncrementsTheLeaseEpoch) {
  const std::string id = Insert(NewJob("train")).id;
  EXPECT_EQ(Claim().lease_epoch, 1);
  ASSERT_EQ(*store_->RequeueRunning(), 1);
  EXPECT_EQ(Stored(id).lease_epoch, 1);  // requeueing does not: only a new claim does
  EXPECT_EQ(Claim().lease_epoch, 2);
}

TEST_F(SqliteJobStoreTest, WritesOfAStaleRunAreAbortedAndChangeNothing) {
  const std::string id = Insert(NewJob("train")).id;
  const JobRecord first = Claim();
  ASSERT_EQ(*store_->RequeueRunning(), 1);
  const JobRecord second = Claim();  // another run of the same job
  ASSERT_EQ(second.lease_epoch, first.lease_epoch + 1);

  JobRecord stale = first;
  stale.progress = 0.5;
  stale.metrics.mutable_train()->set_timesteps(99);
  stale.version = second.version + 10;
  EXPECT_EQ(store_->SaveProgress(stale, first.lease_epoch).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->Renew(id, first.lease_epoch).status().code(), absl::StatusCode::kAborted);
  stale.state = v1::SUCCEEDED;
  stale.result.mutable_train()->set_teacher(id);
  stale.end_time_ms = NowMs();
  EXPECT_EQ(store_->Finish(stale, first.lease_epoch, std::nullopt).code(), absl::StatusCode::kAborted);
  ExpectSameRecord(Stored(id), second);

  // The current run's writes go through.
  EXPECT_TRUE(store_->Renew(id, second.lease_epoch).ok());
  EXPECT_FALSE(*store_->Renew(id, second.lease_epoch));  // nobody asked to cancel it
  JobRecord now = second;
  now.progress = 0.25;
  now.metrics.mutable_train()->set_timesteps(64);
  now.version = second.version + 1;
  ASSERT_TRUE(store_->SaveProgress(now, second.lease_epoch).ok());
  ExpectSameRecord(Stored(id), now);
  now.state = v1::FAILED;
  now.error = "boom";
  now.error_code = static_cast<int>(absl::StatusCode::kInternal);
  now.end_time_ms = NowMs();
  now.version += 1;
  ASSERT_TRUE(store_->Finish(now, second.lease_epoch, std::nullopt).ok());
  ExpectSameRecord(Stored(id), now);
  // A finished run's claim is over too.
  EXPECT_EQ(store_->Renew(id, second.lease_epoch).status().code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->SaveProgress(now, second.lease_epoch).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->Finish(now, second.lease_epoch, std::nullopt).code(), absl::StatusCode::kAborted);
  // And so is that of a job that is gone.
  EXPECT_EQ(store_->Renew("j0123456789abcdef", 1).status().code(), absl::StatusCode::kAborted);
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
  EXPECT_EQ(store_->Cancel("j0123456789abcdef").status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(SqliteJobStoreTest, RequeueRunningPutsRunningJobsBackInTheQueue) {
  const JobRecord a = Insert(NewJob("train"));
  const JobRecord b = Insert(NewJob("train"));
  const JobRecord c = Insert(NewJob("train"));
  const JobRecord done = Insert(NewJob("train", v1::SUCCEEDED));
  JobRecord run_a = Claim();
  Claim();
  run_a.progress = 0.5;
  run_a.metrics.mutable_train()->set_timesteps(10);
  run_a.version += 1;
  ASSERT_TRUE(store_->SaveProgress(run_a, run_a.lease_epoch).ok());

  EXPECT_EQ(*store_->RequeueRunning(), 2);
  for (const JobRecord& job : {a, b}) {
    const JobRecord now = Stored(job.id);
    EXPECT_EQ(now.state, v1::QUEUED);
    EXPECT_EQ(now.progress, 0.0);
    EXPECT_EQ(now.metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);
    EXPECT_EQ(now.start_time_ms, 0);
    EXPECT_GT(now.version, job.version);
  }
  ExpectSameRecord(Stored(c.id), c);
  ExpectSameRecord(Stored(done.id), done);
  // They run again in submission order.
  EXPECT_EQ(Claim().id, a.id);
  EXPECT_EQ(Claim().id, b.id);
  EXPECT_EQ(*store_->RequeueRunning(), 2);
  EXPECT_EQ(*store_->RequeueRunning(), 0);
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
  EXPECT_TRUE(*store_->Renew(asked.id, run.lease_epoch));  // and its renewal says so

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

TEST_F(SqliteJobStoreTest, InsertRefusesReferencesToMissingOrUnfinishedJobs) {
  const JobRecord queued = Insert(NewJob("train"));
  const JobRecord failed = Insert(NewJob("train", v1::FAILED));
  const JobRecord done = Insert(NewJob("train", v1::SUCCEEDED));
  const size_t before = Count();
  for (const std::string& ref : {std::string("j0123456789abcdef"), queued.id, failed.id}) {
    absl::StatusOr<JobRecord> refused = store_->Insert(NewJob("collect"), {done.id, ref}, 0, std::nullopt);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << ref;
    EXPECT_THAT(std::string(refused.status().message()), HasSubstr(ref));
  }
  EXPECT_EQ(Count(), before);  // nothing was stored
  const JobRecord collect = Insert(NewJob("collect"), {done.id, done.id});
  EXPECT_EQ(Stored(collect.id).state, v1::QUEUED);
}

TEST_F(SqliteJobStoreTest, InsertRefusesAQueuedJobBeyondTheQueueLimit) {
  ASSERT_TRUE(store_->Insert(NewJob("train"), {}, 2, std::nullopt).ok());
  ASSERT_TRUE(store_->Insert(NewJob("collect"), {}, 2, std::nullopt).ok());
  absl::StatusOr<JobRecord> full = store_->Insert(NewJob("train"), {}, 2, std::nullopt);
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(full.status().message()), HasSubstr("2"));
  EXPECT_EQ(Count(), 2u);
  // Finished jobs (uploads) are not queued, and a running job no longer waits.
  EXPECT_TRUE(store_->Insert(NewJob("upload", v1::SUCCEEDED), {}, 2, std::nullopt).ok());
  Claim();
  EXPECT_TRUE(store_->Insert(NewJob("train"), {}, 2, std::nullopt).ok());
  EXPECT_EQ(store_->Insert(NewJob("train"), {}, 2, std::nullopt).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST_F(SqliteJobStoreTest, DeleteIsRefusedWhileReferencedOrUnfinished) {
  const JobRecord teacher = Insert(NewJob("train", v1::SUCCEEDED), {}, "teacher bytes");
  const JobRecord dataset = Insert(NewJob("collect", v1::SUCCEEDED), {teacher.id}, "rows");
  const JobRecord queued = Insert(NewJob("train"));
  Insert(NewJob("collect"));
  const JobRecord running = Claim({"collect"});

  absl::Status s = store_->Delete(teacher.id);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(s.message()), HasSubstr(dataset.id));  // names who uses it
  for (const std::string& id : {queued.id, running.id}) {
    EXPECT_EQ(store_->Delete(id).code(), absl::StatusCode::kFailedPrecondition) << id;
  }
  EXPECT_EQ(store_->Delete("j0123456789abcdef").code(), absl::StatusCode::kNotFound);
  // No artifact went while its record stayed.
  EXPECT_EQ(*artifacts_->ReadBytes(teacher.id), "teacher bytes");
  EXPECT_EQ(*artifacts_->ReadBytes(dataset.id), "rows");

  ASSERT_TRUE(store_->Delete(dataset.id).ok());
  EXPECT_EQ(artifacts_->ReadBytes(dataset.id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->Get(dataset.id, false).status().code(), absl::StatusCode::kNotFound);
  // With its user gone the teacher can go too; a cancelled job is finished and can go.
  ASSERT_TRUE(store_->Delete(teacher.id).ok());
  EXPECT_EQ(artifacts_->ReadBytes(teacher.id).status().code(), absl::StatusCode::kNotFound);
  ASSERT_EQ(store_->Cancel(queued.id)->state, v1::CANCELLED);
  ASSERT_TRUE(store_->Delete(queued.id).ok());
  EXPECT_EQ(Count(), 1u);  // the running one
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

TEST_F(SqliteJobStoreTest, ReopeningTheFileKeepsEverything) {
  const JobRecord teacher = Insert(NewJob("train", v1::SUCCEEDED, "", 5));
  const JobRecord child = Insert(NewJob("collect", v1::QUEUED, "j00000000000000aa"), {teacher.id});
  const JobRecord failed = Insert(NewJob("evaluate", v1::FAILED));
  JobRecord running = Claim({"collect"});
  running.progress = 0.75;
  running.metrics.mutable_train()->set_timesteps(123);
  running.version += 1;
  ASSERT_TRUE(store_->SaveProgress(running, running.lease_epoch).ok());
  const JobRecord queued = Insert(NewJob("train"));

  store_.reset();
  OpenStore();
  ASSERT_NE(store_, nullptr);
  ExpectSameRecord(Stored(teacher.id), teacher);
  ExpectSameRecord(Stored(running.id), running);
  ExpectSameRecord(Stored(failed.id), failed);
  ExpectSameRecord(Stored(queued.id), queued);
  EXPECT_EQ(child.id, running.id);
  // The references survive, and sequences continue after the largest.
  EXPECT_EQ(store_->Delete(teacher.id).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_GT(Insert(NewJob("train")).sequence, queued.sequence);
  // A new claim continues the epochs.
  ASSERT_EQ(*store_->RequeueRunning(), 1);
  EXPECT_EQ(Claim({"collect"}).lease_epoch, running.lease_epoch + 1);
}

TEST_F(SqliteJobStoreTest, SequencesAreNeverReusedAfterADelete) {
  Insert(NewJob("train", v1::SUCCEEDED));
  const JobRecord last = Insert(NewJob("train", v1::SUCCEEDED));
  ASSERT_TRUE(store_->Delete(last.id).ok());
  // A page token naming the deleted job still means "after it".
  EXPECT_GT(Insert(NewJob("train")).sequence, last.sequence);
}

TEST_F(SqliteJobStoreTest, ConcurrentClaimsNeverTakeAJobTwice) {
  std::set<std::string> queued;
  for (int i = 0; i < 40; ++i) queued.insert(Insert(NewJob("train")).id);
  std::mutex mu;
  std::multiset<std::string> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      while (true) {
        absl::StatusOr<std::optional<JobRecord>> next =
            store_->ClaimNext({"train"}, "owner-" + std::to_string(t));
        if (!next.ok() || !next->has_value()) return;
        std::lock_guard<std::mutex> lock(mu);
        claimed.insert((*next)->id);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(claimed.size(), queued.size());
  EXPECT_EQ(std::set<std::string>(claimed.begin(), claimed.end()), queued);
}

// Issue 15: one bad row (invalid bytes, an unknown state) stopped xrld from starting at all.
// A checkpoint belongs to the job's current run, survives a restart (RequeueRunning) for the
// next run to resume from, is verified on read, and goes with the job's end or deletion.
TEST_F(SqliteJobStoreTest, CheckpointsAreFencedSurviveARestartAndGoWithTheEnd) {
  const std::string id = Insert(NewJob("train")).id;
  EXPECT_FALSE(store_->LoadCheckpoint(id)->has_value());
  EXPECT_EQ(store_->SaveCheckpoint(id, 1, "queued").code(), absl::StatusCode::kAborted);
  const JobRecord first = Claim();
  ASSERT_TRUE(store_->SaveCheckpoint(id, first.lease_epoch, std::string("one\0", 4)).ok());
  EXPECT_EQ(**store_->LoadCheckpoint(id), std::string("one\0", 4));
  ASSERT_TRUE(store_->SaveCheckpoint(id, first.lease_epoch, "two").ok());
  store_.reset();
  OpenStore();
  ASSERT_EQ(*store_->RequeueRunning(), 1);
  const JobRecord second = Claim();
  EXPECT_EQ(**store_->LoadCheckpoint(id), "two");
  EXPECT_EQ(store_->SaveCheckpoint(id, first.lease_epoch, "stale").code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(**store_->LoadCheckpoint(id), "two");
  ExecSql(DbPath(), "UPDATE checkpoints SET data = x'74776f21';");
  absl::StatusOr<std::optional<std::string>> damaged = store_->LoadCheckpoint(id);
  EXPECT_EQ(damaged.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(damaged.status().message()), HasSubstr(id));
  ASSERT_TRUE(store_->SaveCheckpoint(id, second.lease_epoch, "three").ok());
  JobRecord done = second;
  done.state = v1::SUCCEEDED;
  done.result.mutable_train()->set_teacher(id);
  done.end_time_ms = NowMs();
  ASSERT_TRUE(store_->Finish(done, second.lease_epoch, std::nullopt).ok());
  EXPECT_FALSE(store_->LoadCheckpoint(id)->has_value());
  EXPECT_EQ(store_->SaveCheckpoint(id, second.lease_epoch, "late").code(),
            absl::StatusCode::kAborted);
}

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
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> old = SqliteJobStore::Open(path, artifacts_.get());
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
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> newer = SqliteJobStore::Open(DbPath(), artifacts_.get());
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

}  // namespace
}  // namespace xrl::server
