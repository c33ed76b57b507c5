// The JobStore contract, run against every store (see job_store_conformance.h): inserts and
// sequences, the two views, filters and pages, claims and lease epochs, fencing of stale runs,
// re-queueing, references and the queue bound, deletes with their artifacts, a restart,
// concurrent claims and checkpoints.
#include "tests/server/job_store_conformance.h"

#include <gmock/gmock.h>

#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "tests/server/job_records.h"
#include "tests/server/record_matchers.h"

namespace xrl::server::testing {
namespace {

using ::testing::HasSubstr;

// Inserts `job` (no queue limit) and returns it as stored.
JobRecord Insert(JobStore& store, const JobRecord& job, const std::vector<std::string>& refs = {},
                 const std::optional<std::string>& artifact = std::nullopt) {
  absl::StatusOr<JobRecord> stored = store.Insert(job, refs, 0, artifact);
  EXPECT_TRUE(stored.ok()) << stored.status();
  return stored.ok() ? *stored : JobRecord{};
}

// Claims the next job of `kinds`, which must exist.
JobRecord Claim(JobStore& store, const std::vector<std::string>& kinds = {"train"}) {
  absl::StatusOr<std::optional<JobRecord>> claimed = store.ClaimNext(kinds, "test-owner");
  EXPECT_TRUE(claimed.ok()) << claimed.status();
  if (!claimed.ok() || !claimed->has_value()) {
    ADD_FAILURE() << "nothing to claim";
    return {};
  }
  return **claimed;
}

JobRecord Stored(JobStore& store, const std::string& id, bool full = true) {
  absl::StatusOr<JobRecord> job = store.Get(id, full);
  EXPECT_TRUE(job.ok()) << job.status();
  return job.ok() ? *job : JobRecord{};
}

size_t Count(JobStore& store) {
  JobFilter all;
  all.limit = 1000;
  return store.List(all)->jobs.size();
}

TEST_P(JobStoreConformanceTest, InsertAssignsIncreasingSequences) {
  std::vector<JobRecord> stored;
  for (const char* kind : {"train", "collect", "evaluate", "train"}) {
    stored.push_back(Insert(store(), NewJob(kind)));
  }
  EXPECT_GE(stored[0].sequence, 1);
  for (size_t i = 1; i < stored.size(); ++i) {
    EXPECT_GT(stored[i].sequence, stored[i - 1].sequence);
  }
  // The returned record is the stored one.
  for (const JobRecord& job : stored) ExpectSameRecord(Stored(store(), job.id), job);
  // A taken id is refused, and nothing changes.
  JobRecord twin = NewJob("train");
  twin.id = stored[1].id;
  EXPECT_EQ(store().Insert(twin, {}, 0, std::nullopt).status().code(),
            absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(Stored(store(), stored[1].id).kind, JobKindId::kCollect);
  EXPECT_EQ(Count(store()), 4u);
}

TEST_P(JobStoreConformanceTest, GetFullHasResultAndMetricsBasicHasNeither) {
  JobRecord done = NewJob("train", v1::SUCCEEDED, "j00000000000000aa", 3);
  done.start_time_ms = done.create_time_ms + 5;
  done.end_time_ms = done.create_time_ms + 9;
  done.version = 4;
  const JobRecord stored = Insert(store(), done);
  const JobRecord full = Stored(store(), done.id, /*full=*/true);
  ExpectSameRecord(full, stored);
  EXPECT_EQ(full.result.train().timesteps(), 300);
  EXPECT_EQ(full.metrics.train().timesteps(), 300);

  const JobRecord basic = Stored(store(), done.id, /*full=*/false);
  EXPECT_EQ(basic.result.kind_case(), v1::JobResult::KIND_NOT_SET);
  EXPECT_EQ(basic.metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);
  // Everything else is there.
  JobRecord without = stored;
  without.result.Clear();
  without.metrics.Clear();
  ExpectSameRecord(basic, without);

  EXPECT_EQ(store().Get("j0123456789abcdef", true).status().code(), absl::StatusCode::kNotFound);
}

TEST_P(JobStoreConformanceTest, ListFiltersByKindStateAndParent) {
  const std::string parent = Insert(store(), NewJob("pipeline")).id;
  const std::string t1 = Insert(store(), NewJob("train", v1::QUEUED, parent)).id;
  const std::string c1 = Insert(store(), NewJob("collect", v1::QUEUED, parent)).id;
  const std::string t2 = Insert(store(), NewJob("train", v1::SUCCEEDED)).id;
  const std::string t3 = Insert(store(), NewJob("train", v1::FAILED, parent)).id;

  JobFilter filter;
  filter.kind = JobKindId::kTrain;
  EXPECT_EQ(Ids(*store().List(filter)), (std::vector<std::string>{t1, t2, t3}));
  filter = {};
  filter.state = v1::QUEUED;
  EXPECT_EQ(Ids(*store().List(filter)), (std::vector<std::string>{parent, t1, c1}));
  filter = {};
  filter.parent = parent;
  EXPECT_EQ(Ids(*store().List(filter)), (std::vector<std::string>{t1, c1, t3}));
  filter.kind = JobKindId::kTrain;
  filter.state = v1::FAILED;
  EXPECT_EQ(Ids(*store().List(filter)), (std::vector<std::string>{t3}));
  filter.kind = JobKindId::kEvaluate;
  const JobPage none = *store().List(filter);
  EXPECT_TRUE(none.jobs.empty());
  EXPECT_EQ(none.next_after, 0);
}

TEST_P(JobStoreConformanceTest, ListPagesPastOnePage) {
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(Insert(store(), NewJob("train")).id);
  JobFilter filter;
  filter.limit = 2;
  std::vector<std::vector<std::string>> pages;
  do {
    const JobPage page = *store().List(filter);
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
  filter.after_sequence = Stored(store(), ids[2]).sequence;
  const JobPage last = *store().List(filter);
  EXPECT_EQ(Ids(last), (std::vector<std::string>{ids[3], ids[4]}));
  EXPECT_EQ(last.next_after, 0);
  // Past the end.
  filter.after_sequence = Stored(store(), ids[4]).sequence;
  EXPECT_TRUE(store().List(filter)->jobs.empty());
}

TEST_P(JobStoreConformanceTest, ByteCapEndsAPageEarlyButKeepsAtLeastOneJob) {
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(Insert(store(), BigJob(2000)).id);  // ~40 KB each
  JobFilter filter;
  filter.full = true;
  filter.max_bytes = 1;  // smaller than any job
  std::vector<std::string> seen;
  int pages = 0;
  do {
    const JobPage page = *store().List(filter);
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
  JobPage page = *store().List(filter);
  EXPECT_EQ(Ids(page), (std::vector<std::string>{ids[0], ids[1]}));
  EXPECT_EQ(page.next_after, page.jobs.back().sequence);
  filter.full = false;
  page = *store().List(filter);
  EXPECT_EQ(Ids(page), ids);
  EXPECT_EQ(page.next_after, 0);
}

TEST_P(JobStoreConformanceTest, ClaimsTakeTheOldestQueuedJobOfTheGivenKinds) {
  const JobRecord done = Insert(store(), NewJob("train", v1::SUCCEEDED));
  const JobRecord t1 = Insert(store(), NewJob("train"));
  const JobRecord c1 = Insert(store(), NewJob("collect"));
  const JobRecord t2 = Insert(store(), NewJob("train"));
  const JobRecord p1 = Insert(store(), NewJob("pipeline"));

  EXPECT_EQ(Claim(store(), {"collect"}).id, c1.id);
  const JobRecord train = Claim(store(), {"evaluate", "train"});
  EXPECT_EQ(train.id, t1.id);  // the oldest queued one, not the finished one before it
  EXPECT_EQ(train.state, v1::RUNNING);
  EXPECT_GE(train.start_time_ms, t1.create_time_ms);
  EXPECT_EQ(train.lease_epoch, t1.lease_epoch + 1);
  EXPECT_GT(train.version, t1.version);
  ExpectSameRecord(Stored(store(), t1.id), train);
  EXPECT_EQ(Claim(store(), {"train"}).id, t2.id);

  // Nothing of those kinds waits any more; the pipeline is never taken for them.
  for (const std::vector<std::string>& kinds :
       std::vector<std::vector<std::string>>{{"train"}, {"collect", "train"}, {}}) {
    absl::StatusOr<std::optional<JobRecord>> none = store().ClaimNext(kinds, "test-owner");
    ASSERT_TRUE(none.ok()) << none.status();
    EXPECT_FALSE(none->has_value());
  }
  EXPECT_EQ(Stored(store(), p1.id).state, v1::QUEUED);
  EXPECT_EQ(Stored(store(), done.id).state, v1::SUCCEEDED);
  EXPECT_EQ(Claim(store(), {"pipeline"}).id, p1.id);
}

TEST_P(JobStoreConformanceTest, EveryClaimIncrementsTheLeaseEpoch) {
  const std::string id = Insert(store(), NewJob("train")).id;
  EXPECT_EQ(Claim(store()).lease_epoch, 1);
  ASSERT_EQ(*store().RequeueRunning(), 1);
  EXPECT_EQ(Stored(store(), id).lease_epoch, 1);  // requeueing does not: only a new claim does
  EXPECT_EQ(Claim(store()).lease_epoch, 2);
}

TEST_P(JobStoreConformanceTest, WritesOfAStaleRunAreAbortedAndChangeNothing) {
  const std::string id = Insert(store(), NewJob("train")).id;
  const JobRecord first = Claim(store());
  ASSERT_EQ(*store().RequeueRunning(), 1);
  const JobRecord second = Claim(store());  // another run of the same job
  ASSERT_EQ(second.lease_epoch, first.lease_epoch + 1);

  JobRecord stale = first;
  stale.progress = 0.5;
  stale.metrics.mutable_train()->set_timesteps(99);
  stale.version = second.version + 10;
  EXPECT_EQ(store().SaveProgress(stale, first.lease_epoch).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store().Renew(id, first.lease_epoch).status().code(), absl::StatusCode::kAborted);
  stale.state = v1::SUCCEEDED;
  stale.result.mutable_train()->set_teacher(id);
  stale.end_time_ms = NowMs();
  EXPECT_EQ(store().Finish(stale, first.lease_epoch, "stale bytes").code(),
            absl::StatusCode::kAborted);
  ExpectSameRecord(Stored(store(), id), second);
  EXPECT_EQ(artifacts().ReadBytes(id).status().code(), absl::StatusCode::kNotFound);

  // The current run's writes go through.
  EXPECT_TRUE(store().Renew(id, second.lease_epoch).ok());
  EXPECT_FALSE(*store().Renew(id, second.lease_epoch));  // nobody asked to cancel it
  JobRecord now = second;
  now.progress = 0.25;
  now.metrics.mutable_train()->set_timesteps(64);
  now.version = second.version + 1;
  ASSERT_TRUE(store().SaveProgress(now, second.lease_epoch).ok());
  ExpectSameRecord(Stored(store(), id), now);
  now.state = v1::FAILED;
  now.error = "boom";
  now.error_code = static_cast<int>(absl::StatusCode::kInternal);
  now.end_time_ms = NowMs();
  now.version += 1;
  ASSERT_TRUE(store().Finish(now, second.lease_epoch, std::nullopt).ok());
  ExpectSameRecord(Stored(store(), id), now);
  // A finished run's claim is over too.
  EXPECT_EQ(store().Renew(id, second.lease_epoch).status().code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store().SaveProgress(now, second.lease_epoch).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store().Finish(now, second.lease_epoch, std::nullopt).code(),
            absl::StatusCode::kAborted);
  // And so is that of a job that is gone.
  EXPECT_EQ(store().Renew("j0123456789abcdef", 1).status().code(), absl::StatusCode::kAborted);
}

TEST_P(JobStoreConformanceTest, ASucceededRunCommitsItsResultAndArtifactTogether) {
  const std::string id = Insert(store(), NewJob("train")).id;
  JobRecord run = Claim(store());
  run.state = v1::SUCCEEDED;
  run.progress = 1.0;
  run.result.mutable_train()->set_teacher(id);
  run.end_time_ms = NowMs();
  run.version += 1;
  ASSERT_TRUE(store().Finish(run, run.lease_epoch, std::string("teacher\0bytes", 13)).ok());
  ExpectSameRecord(Stored(store(), id), run);
  EXPECT_EQ(*artifacts().ReadBytes(id), std::string("teacher\0bytes", 13));
  EXPECT_EQ(*artifacts().Size(id), 13);
}

TEST_P(JobStoreConformanceTest, RequeueRunningPutsRunningJobsBackInTheQueue) {
  const JobRecord a = Insert(store(), NewJob("train"));
  const JobRecord b = Insert(store(), NewJob("train"));
  const JobRecord c = Insert(store(), NewJob("train"));
  const JobRecord done = Insert(store(), NewJob("train", v1::SUCCEEDED));
  JobRecord run_a = Claim(store());
  Claim(store());
  run_a.progress = 0.5;
  run_a.metrics.mutable_train()->set_timesteps(10);
  run_a.version += 1;
  ASSERT_TRUE(store().SaveProgress(run_a, run_a.lease_epoch).ok());

  EXPECT_EQ(*store().RequeueRunning(), 2);
  for (const JobRecord& job : {a, b}) {
    const JobRecord now = Stored(store(), job.id);
    EXPECT_EQ(now.state, v1::QUEUED);
    EXPECT_EQ(now.progress, 0.0);
    EXPECT_EQ(now.metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);
    EXPECT_EQ(now.start_time_ms, 0);
    EXPECT_GT(now.version, job.version);
  }
  ExpectSameRecord(Stored(store(), c.id), c);
  ExpectSameRecord(Stored(store(), done.id), done);
  // They run again in submission order.
  EXPECT_EQ(Claim(store()).id, a.id);
  EXPECT_EQ(Claim(store()).id, b.id);
  EXPECT_EQ(*store().RequeueRunning(), 2);
  EXPECT_EQ(*store().RequeueRunning(), 0);
}

TEST_P(JobStoreConformanceTest, ACancelledQueuedJobIsNeverClaimedAndAFinishedOneStaysAsItIs) {
  const JobRecord queued = Insert(store(), NewJob("train"));
  const JobRecord done = Insert(store(), NewJob("train", v1::SUCCEEDED));
  const JobRecord cancelled = *store().Cancel(queued.id);
  EXPECT_EQ(cancelled.state, v1::CANCELLED);
  EXPECT_EQ(cancelled.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_FALSE(cancelled.error.empty());
  EXPECT_GE(cancelled.end_time_ms, queued.create_time_ms);
  EXPECT_EQ(cancelled.version, queued.version + 1);
  ExpectSameRecord(Stored(store(), queued.id), cancelled);
  EXPECT_FALSE(store().ClaimNext({"train"}, "test-owner")->has_value());
  // Cancelling twice, or a finished job, changes nothing.
  ExpectSameRecord(*store().Cancel(queued.id), cancelled);
  ExpectSameRecord(*store().Cancel(done.id), done);
  EXPECT_EQ(store().Cancel("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
}

TEST_P(JobStoreConformanceTest, InsertRefusesReferencesToMissingOrUnfinishedJobs) {
  const JobRecord queued = Insert(store(), NewJob("train"));
  const JobRecord failed = Insert(store(), NewJob("train", v1::FAILED));
  const JobRecord done = Insert(store(), NewJob("train", v1::SUCCEEDED));
  const size_t before = Count(store());
  for (const std::string& ref : {std::string("j0123456789abcdef"), queued.id, failed.id}) {
    absl::StatusOr<JobRecord> refused =
        store().Insert(NewJob("collect"), {done.id, ref}, 0, std::nullopt);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << ref;
    EXPECT_THAT(std::string(refused.status().message()), HasSubstr(ref));
  }
  EXPECT_EQ(Count(store()), before);  // nothing was stored
  const JobRecord collect = Insert(store(), NewJob("collect"), {done.id, done.id});
  EXPECT_EQ(Stored(store(), collect.id).state, v1::QUEUED);
}

TEST_P(JobStoreConformanceTest, InsertRefusesAQueuedJobBeyondTheQueueLimit) {
  ASSERT_TRUE(store().Insert(NewJob("train"), {}, 2, std::nullopt).ok());
  ASSERT_TRUE(store().Insert(NewJob("collect"), {}, 2, std::nullopt).ok());
  absl::StatusOr<JobRecord> full = store().Insert(NewJob("train"), {}, 2, std::nullopt);
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(full.status().message()), HasSubstr("2"));
  EXPECT_EQ(Count(store()), 2u);
  // Finished jobs (uploads) are not queued, and a running job no longer waits.
  EXPECT_TRUE(store().Insert(NewJob("upload", v1::SUCCEEDED), {}, 2, std::nullopt).ok());
  Claim(store());
  EXPECT_TRUE(store().Insert(NewJob("train"), {}, 2, std::nullopt).ok());
  EXPECT_EQ(store().Insert(NewJob("train"), {}, 2, std::nullopt).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST_P(JobStoreConformanceTest, DeleteIsRefusedWhileReferencedOrUnfinished) {
  const JobRecord teacher = Insert(store(), NewJob("train", v1::SUCCEEDED), {}, "teacher bytes");
  const JobRecord dataset = Insert(store(), NewJob("collect", v1::SUCCEEDED), {teacher.id}, "rows");
  const JobRecord queued = Insert(store(), NewJob("train"));
  Insert(store(), NewJob("collect"));
  const JobRecord running = Claim(store(), {"collect"});

  absl::Status s = store().Delete(teacher.id);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(s.message()), HasSubstr(dataset.id));  // names who uses it
  for (const std::string& id : {queued.id, running.id}) {
    EXPECT_EQ(store().Delete(id).code(), absl::StatusCode::kFailedPrecondition) << id;
  }
  EXPECT_EQ(store().Delete("j0123456789abcdef").code(), absl::StatusCode::kNotFound);
  // No artifact went while its record stayed.
  EXPECT_EQ(*artifacts().ReadBytes(teacher.id), "teacher bytes");
  EXPECT_EQ(*artifacts().ReadBytes(dataset.id), "rows");

  ASSERT_TRUE(store().Delete(dataset.id).ok());
  EXPECT_EQ(artifacts().ReadBytes(dataset.id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store().Get(dataset.id, false).status().code(), absl::StatusCode::kNotFound);
  // With its user gone the teacher can go too; a cancelled job is finished and can go.
  ASSERT_TRUE(store().Delete(teacher.id).ok());
  EXPECT_EQ(artifacts().ReadBytes(teacher.id).status().code(), absl::StatusCode::kNotFound);
  ASSERT_EQ(store().Cancel(queued.id)->state, v1::CANCELLED);
  ASSERT_TRUE(store().Delete(queued.id).ok());
  EXPECT_EQ(Count(store()), 1u);  // the running one
}

TEST_P(JobStoreConformanceTest, ReopeningKeepsEverything) {
  const JobRecord teacher = Insert(store(), NewJob("train", v1::SUCCEEDED, "", 5), {}, "t");
  const JobRecord child =
      Insert(store(), NewJob("collect", v1::QUEUED, "j00000000000000aa"), {teacher.id});
  const JobRecord failed = Insert(store(), NewJob("evaluate", v1::FAILED));
  JobRecord running = Claim(store(), {"collect"});
  running.progress = 0.75;
  running.metrics.mutable_train()->set_timesteps(123);
  running.version += 1;
  ASSERT_TRUE(store().SaveProgress(running, running.lease_epoch).ok());
  const JobRecord queued = Insert(store(), NewJob("train"));

  harness_->Reopen();
  ASSERT_NE(harness_->store(), nullptr);
  ExpectSameRecord(Stored(store(), teacher.id), teacher);
  ExpectSameRecord(Stored(store(), running.id), running);
  ExpectSameRecord(Stored(store(), failed.id), failed);
  ExpectSameRecord(Stored(store(), queued.id), queued);
  EXPECT_EQ(child.id, running.id);
  EXPECT_EQ(*artifacts().ReadBytes(teacher.id), "t");
  // The references survive, and sequences continue after the largest.
  EXPECT_EQ(store().Delete(teacher.id).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_GT(Insert(store(), NewJob("train")).sequence, queued.sequence);
  // A new claim continues the epochs.
  ASSERT_EQ(*store().RequeueRunning(), 1);
  EXPECT_EQ(Claim(store(), {"collect"}).lease_epoch, running.lease_epoch + 1);
}

TEST_P(JobStoreConformanceTest, SequencesAreNeverReusedAfterADelete) {
  Insert(store(), NewJob("train", v1::SUCCEEDED));
  const JobRecord last = Insert(store(), NewJob("train", v1::SUCCEEDED));
  ASSERT_TRUE(store().Delete(last.id).ok());
  // A page token naming the deleted job still means "after it".
  EXPECT_GT(Insert(store(), NewJob("train")).sequence, last.sequence);
}

TEST_P(JobStoreConformanceTest, ConcurrentClaimsNeverTakeAJobTwice) {
  std::set<std::string> queued;
  for (int i = 0; i < 40; ++i) queued.insert(Insert(store(), NewJob("train")).id);
  std::mutex mu;
  std::multiset<std::string> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      while (true) {
        absl::StatusOr<std::optional<JobRecord>> next =
            store().ClaimNext({"train"}, "owner-" + std::to_string(t));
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

// A checkpoint belongs to the job's current run, survives a restart (RequeueRunning) for the
// next run to resume from, and goes with the job's end.
TEST_P(JobStoreConformanceTest, CheckpointsAreFencedSurviveARestartAndGoWithTheEnd) {
  const std::string id = Insert(store(), NewJob("train")).id;
  EXPECT_FALSE(store().LoadCheckpoint(id)->has_value());
  EXPECT_EQ(store().SaveCheckpoint(id, 1, "queued").code(), absl::StatusCode::kAborted);
  const JobRecord first = Claim(store());
  ASSERT_TRUE(store().SaveCheckpoint(id, first.lease_epoch, std::string("one\0", 4)).ok());
  EXPECT_EQ(**store().LoadCheckpoint(id), std::string("one\0", 4));
  ASSERT_TRUE(store().SaveCheckpoint(id, first.lease_epoch, "two").ok());
  harness_->Reopen();
  ASSERT_EQ(*store().RequeueRunning(), 1);
  const JobRecord second = Claim(store());
  EXPECT_EQ(**store().LoadCheckpoint(id), "two");
  EXPECT_EQ(store().SaveCheckpoint(id, first.lease_epoch, "stale").code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(**store().LoadCheckpoint(id), "two");
  ASSERT_TRUE(store().SaveCheckpoint(id, second.lease_epoch, "three").ok());
  JobRecord done = second;
  done.state = v1::SUCCEEDED;
  done.result.mutable_train()->set_teacher(id);
  done.end_time_ms = NowMs();
  ASSERT_TRUE(store().Finish(done, second.lease_epoch, std::nullopt).ok());
  EXPECT_FALSE(store().LoadCheckpoint(id)->has_value());
  EXPECT_EQ(store().SaveCheckpoint(id, second.lease_epoch, "late").code(),
            absl::StatusCode::kAborted);
}

// Registered environments: put, replace, list by id, delete, survive a restart.
TEST_P(JobStoreConformanceTest, RegisteredEnvsAreKeptReplacedListedAndDeleted) {
  EXPECT_TRUE(store().ListEnvs()->empty());
  ASSERT_TRUE(store().PutEnv({"b-env", "127.0.0.1:1", "", std::string("d\0b", 3), 5}).ok());
  ASSERT_TRUE(store().PutEnv({"a-env", "127.0.0.1:2", "CartPole-v1", "da", 6}).ok());
  ASSERT_TRUE(store().PutEnv({"b-env", "127.0.0.1:3", "", "d2", 7}).ok());
  harness_->Reopen();
  absl::StatusOr<std::vector<StoredEnv>> envs = store().ListEnvs();
  ASSERT_TRUE(envs.ok()) << envs.status();
  ASSERT_EQ(envs->size(), 2u);
  EXPECT_EQ((*envs)[0].id, "a-env");
  EXPECT_EQ((*envs)[0].ppo_preset, "CartPole-v1");
  EXPECT_EQ((*envs)[0].description, "da");
  EXPECT_EQ((*envs)[0].create_time_ms, 6);
  EXPECT_EQ((*envs)[1].id, "b-env");
  EXPECT_EQ((*envs)[1].target, "127.0.0.1:3");
  EXPECT_EQ((*envs)[1].description, "d2");
  ASSERT_TRUE(store().DeleteEnv("a-env").ok());
  EXPECT_EQ(store().DeleteEnv("a-env").code(), absl::StatusCode::kNotFound);
  ASSERT_EQ(store().ListEnvs()->size(), 1u);
}

}  // namespace
}  // namespace xrl::server::testing
