// The shared job store against a real PostgreSQL server (tests/pg/pg_server.sh, started once
// per ctest run by the pg fixture; XRL_TEST_PG_HOST names its socket directory). Each test
// gets a database of its own.
#include "server/pg_job_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "tests/server/job_records.h"
#include "tests/server/job_store_conformance.h"

namespace xrl::server {
namespace {

using ::testing::HasSubstr;
using testing::JobStoreConformanceTest;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

// The server runs as postgres when the tests run as root (tests/pg/pg_server.sh).
std::string PgUser() {
  if (getuid() == 0) return "postgres";
  const passwd* pw = getpwuid(getuid());
  return pw != nullptr ? pw->pw_name : "";
}

PgTarget TargetFor(const std::string& db) {
  return {absl::StrCat("postgresql://", PgUser(), "@/", db, "?host=", Env("XRL_TEST_PG_HOST")),
          std::nullopt};
}

// Waits up to `limit` for `done`.
template <typename Pred>
bool Eventually(Pred done, std::chrono::milliseconds limit = std::chrono::seconds(5)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

// A fresh database on the test server, for the conformance suite.
class PgHarness final : public testing::JobStoreHarness {
 public:
  PgHarness() {
    EXPECT_FALSE(Env("XRL_TEST_PG_HOST").empty()) << "no PostgreSQL: run through ctest";
    std::random_device rd;
    db_ = absl::StrCat("xrl_conformance_", getpid(), "_", rd() % 1000000);
    absl::StatusOr<std::unique_ptr<PgConnection>> admin = PgConnection::Open(TargetFor("postgres"));
    EXPECT_TRUE(admin.ok()) << admin.status();
    if (!admin.ok()) return;
    admin_ = *std::move(admin);
    EXPECT_TRUE(admin_->Run(absl::StrCat("CREATE DATABASE ", db_)).ok());
    Reopen();
  }
  ~PgHarness() override {
    store_.reset();
    if (admin_ != nullptr) {
      EXPECT_TRUE(admin_->Run(absl::StrCat("DROP DATABASE IF EXISTS ", db_, " WITH (FORCE)")).ok());
    }
  }
  JobStore* store() override { return store_.get(); }
  const ArtifactStore* artifacts() override {
    return store_ != nullptr ? store_->artifacts() : nullptr;
  }
  void Reopen() override {
    store_.reset();
    PgStoreOptions options;
    options.target = TargetFor(db_);
    absl::StatusOr<std::unique_ptr<PgJobStore>> store = PgJobStore::Open(options);
    EXPECT_TRUE(store.ok()) << store.status();
    if (store.ok()) store_ = *std::move(store);
  }

 private:
  std::string db_;
  std::unique_ptr<PgConnection> admin_;
  std::unique_ptr<PgJobStore> store_;
};

INSTANTIATE_TEST_SUITE_P(
    Pg, JobStoreConformanceTest,
    ::testing::Values(testing::JobStoreKind{
        "Pg", [] { return std::unique_ptr<testing::JobStoreHarness>(new PgHarness); }}),
    testing::JobStoreKindName);

class PgJobStoreTest : public ::testing::Test {
 protected:
  static constexpr auto kTtl = std::chrono::milliseconds(300);

  void SetUp() override {
    ASSERT_FALSE(Env("XRL_TEST_PG_HOST").empty())
        << "no PostgreSQL for this test: run it through ctest (the pg fixture starts one), or "
           "start tests/pg/pg_server.sh and set XRL_TEST_PG_HOST to its socket dir";
    std::random_device rd;
    db_ = absl::StrCat("xrl_test_", getpid(), "_", rd() % 1000000);
    absl::StatusOr<std::unique_ptr<PgConnection>> admin = PgConnection::Open(TargetFor("postgres"));
    ASSERT_TRUE(admin.ok()) << admin.status();
    admin_ = *std::move(admin);
    ASSERT_TRUE(admin_->Run(absl::StrCat("CREATE DATABASE ", db_)).ok());
    store_ = Open();
    ASSERT_NE(store_, nullptr);
  }

  void TearDown() override {
    stores_.clear();
    store_.reset();
    if (admin_ != nullptr) {
      EXPECT_TRUE(admin_->Run(absl::StrCat("DROP DATABASE IF EXISTS ", db_, " WITH (FORCE)")).ok());
    }
  }

  // Another replica's store on the same database.
  std::unique_ptr<PgJobStore> Open(std::chrono::milliseconds backoff = std::chrono::milliseconds(0),
                                   int pool = 2) {
    PgStoreOptions options;
    options.target = TargetFor(db_);
    options.lease_ttl = kTtl;
    options.retry_backoff = backoff;
    options.pool_size = pool;
    absl::StatusOr<std::unique_ptr<PgJobStore>> store = PgJobStore::Open(options);
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? *std::move(store) : nullptr;
  }

  absl::Status Sql(const std::string& sql) {
    absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(TargetFor(db_));
    if (!conn.ok()) return conn.status();
    return (*conn)->Run(sql);
  }

  JobRecord Insert(const JobRecord& job, const std::vector<std::string>& refs = {},
                   const std::optional<std::string>& artifact = std::nullopt) {
    absl::StatusOr<JobRecord> stored = store_->Insert(job, refs, 0, artifact);
    EXPECT_TRUE(stored.ok()) << stored.status();
    return stored.ok() ? *stored : JobRecord{};
  }
  JobRecord Claim(PgJobStore* store, const std::vector<std::string>& kinds = {"train"}) {
    absl::StatusOr<std::optional<JobRecord>> claimed = store->ClaimNext(kinds, "test-owner");
    EXPECT_TRUE(claimed.ok()) << claimed.status();
    if (!claimed.ok() || !claimed->has_value()) {
      ADD_FAILURE() << "nothing to claim";
      return {};
    }
    return **claimed;
  }
  JobRecord Stored(const std::string& id) { return *store_->Get(id, /*full=*/true); }
  // The run `claimed` ended SUCCEEDED with `artifact`.
  static JobRecord Succeeded(JobRecord claimed) {
    claimed.state = v1::SUCCEEDED;
    claimed.progress = 1.0;
    claimed.result.mutable_train()->set_teacher(claimed.id);
    claimed.end_time_ms = NowMs();
    ++claimed.version;
    return claimed;
  }

  std::string db_;
  std::unique_ptr<PgConnection> admin_;
  std::unique_ptr<PgJobStore> store_;
  std::vector<std::unique_ptr<PgJobStore>> stores_;
};

TEST_F(PgJobStoreTest, EightConcurrentClaimersOnFourReplicasNeverTakeAJobTwice) {
  std::set<std::string> queued;
  for (int i = 0; i < 80; ++i) queued.insert(Insert(NewJob("train")).id);
  for (int r = 0; r < 4; ++r) stores_.push_back(Open(std::chrono::milliseconds(0), 2));
  std::mutex mu;
  std::multiset<std::string> claimed;
  std::vector<std::thread> threads;
  std::atomic<int> errors{0};
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      PgJobStore* store = stores_[t % 4].get();
      while (true) {
        absl::StatusOr<std::optional<JobRecord>> next =
            store->ClaimNext({"train"}, "owner-" + std::to_string(t));
        if (!next.ok()) ++errors;
        if (!next.ok() || !next->has_value()) return;
        std::lock_guard<std::mutex> lock(mu);
        claimed.insert((*next)->id);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(claimed.size(), queued.size());
  EXPECT_EQ(std::set<std::string>(claimed.begin(), claimed.end()), queued);
}

TEST_F(PgJobStoreTest, AnExpiredLeaseIsReapedAndTheStaleRunIsFenced) {
  const std::string id = Insert(NewJob("train")).id;
  const JobRecord first = Claim(store_.get());
  // Renewals keep the lease alive past its TTL.
  for (int i = 0; i < 4; ++i) {
    std::this_thread::sleep_for(kTtl / 3);
    ASSERT_TRUE(store_->Renew(id, first.lease_epoch).ok());
  }
  EXPECT_EQ(*store_->ReapExpired(3), 0);
  // Without renewals it lapses (the database's clock decides) and the reaper re-queues it.
  std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));
  EXPECT_EQ(*store_->ReapExpired(3), 1);
  EXPECT_EQ(Stored(id).state, v1::QUEUED);

  const JobRecord second = Claim(store_.get());
  EXPECT_EQ(second.lease_epoch, first.lease_epoch + 1);
  // Every write of the stale run changes nothing.
  JobRecord stale = first;
  stale.progress = 0.5;
  stale.version = second.version + 10;
  EXPECT_EQ(store_->Renew(id, first.lease_epoch).status().code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->SaveProgress(stale, first.lease_epoch).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->Finish(Succeeded(stale), first.lease_epoch, "stale bytes").code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(Stored(id).state, v1::RUNNING);
  EXPECT_EQ(Stored(id).version, second.version);
  EXPECT_EQ(store_->artifacts()->ReadBytes(id).status().code(), absl::StatusCode::kNotFound);
  // The current run commits its result and artifact together.
  ASSERT_TRUE(store_->Finish(Succeeded(second), second.lease_epoch, "teacher bytes").ok());
  EXPECT_EQ(Stored(id).state, v1::SUCCEEDED);
  EXPECT_EQ(*store_->artifacts()->ReadBytes(id), "teacher bytes");
  // A finished run's claim is over too.
  EXPECT_EQ(store_->Renew(id, second.lease_epoch).status().code(), absl::StatusCode::kAborted);
}

TEST_F(PgJobStoreTest, AJobWhoseServerKeepsDyingFailsAfterMaxAttempts) {
  const std::string id = Insert(NewJob("train")).id;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    Claim(store_.get());
    std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));
    ASSERT_EQ(*store_->ReapExpired(/*max_attempts=*/2), 1);
  }
  const JobRecord failed = Stored(id);
  EXPECT_EQ(failed.state, v1::FAILED);
  EXPECT_EQ(failed.error_code, static_cast<int>(absl::StatusCode::kAborted));
  EXPECT_THAT(failed.error, HasSubstr("2 attempts"));
  EXPECT_THAT(failed.error, HasSubstr("max_attempts is 2"));
  EXPECT_FALSE(store_->ClaimNext({"train"}, "x")->has_value());
}

TEST_F(PgJobStoreTest, ARunHandedBackAtShutdownIsQueuedAtOnceAndNotCountedAsAnAttempt) {
  const std::string id = Insert(NewJob("train")).id;
  int64_t epoch = 0;
  for (int i = 0; i < 3; ++i) {
    const JobRecord run = Claim(store_.get());
    EXPECT_GT(run.lease_epoch, epoch);
    epoch = run.lease_epoch;
    ASSERT_TRUE(store_->Release(id, epoch).ok());
    EXPECT_EQ(Stored(id).state, v1::QUEUED);
    EXPECT_EQ(store_->Release(id, epoch).code(), absl::StatusCode::kAborted);  // not its run now
  }
  // Three orderly shutdowns later the job still has its one attempt.
  Claim(store_.get());
  std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));
  ASSERT_EQ(*store_->ReapExpired(/*max_attempts=*/1), 1);
  EXPECT_THAT(Stored(id).error, HasSubstr("each of 1 attempts"));
}

TEST_F(PgJobStoreTest, AReQueuedJobWaitsItsBackOff) {
  std::unique_ptr<PgJobStore> slow = Open(std::chrono::milliseconds(700));
  const std::string id = Insert(NewJob("train")).id;
  Claim(slow.get());
  std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));
  ASSERT_EQ(*slow->ReapExpired(3), 1);
  EXPECT_FALSE(slow->ClaimNext({"train"}, "x")->has_value());  // attempt 1 x 700 ms to wait
  EXPECT_TRUE(Eventually([&] { return slow->ClaimNext({"train"}, "x")->has_value(); }));
}

TEST_F(PgJobStoreTest, ACancelReachesTheRunOnAnotherReplica) {
  // Declared before the store whose listener uses them, so they outlive its thread.
  std::mutex mu;
  std::vector<JobEvent> events;
  std::unique_ptr<PgJobStore> other = Open();
  other->SetListener([&](const JobEvent& e) {
    std::lock_guard<std::mutex> lock(mu);
    events.push_back(e);
  });
  auto heard = [&](JobEvent::Kind kind, const std::string& id) {
    return Eventually([&] {
      std::lock_guard<std::mutex> lock(mu);
      return std::any_of(events.begin(), events.end(),
                         [&](const JobEvent& e) { return e.kind == kind && e.job_id == id; });
    });
  };
  const std::string queued = Insert(NewJob("train")).id;
  EXPECT_TRUE(heard(JobEvent::Kind::kQueued, queued));
  const JobRecord running = Claim(other.get());
  ASSERT_EQ(running.id, queued);
  EXPECT_FALSE(*other->Renew(queued, running.lease_epoch));

  // Cancelling through this replica marks the run, tells the other one, and its renewal says so.
  const JobRecord after = *store_->Cancel(queued);
  EXPECT_EQ(after.state, v1::RUNNING);
  EXPECT_GT(after.version, running.version);
  EXPECT_TRUE(heard(JobEvent::Kind::kCancelled, queued));
  EXPECT_TRUE(*other->Renew(queued, running.lease_epoch));
  // A queued job is cancelled at once; a finished one stays as it is.
  const std::string waiting = Insert(NewJob("train")).id;
  EXPECT_EQ(store_->Cancel(waiting)->state, v1::CANCELLED);
  EXPECT_EQ(store_->Cancel(waiting)->version, Stored(waiting).version);
  EXPECT_EQ(store_->Cancel("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
  other->SetListener(nullptr);
}

TEST_F(PgJobStoreTest, ArtifactsAreContentAddressedStreamedAndGoWithTheirLastJob) {
  std::string big(3 << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 7919 % 251);
  const JobRecord a = Insert(NewJob("train", v1::SUCCEEDED), {}, big);
  Insert(NewJob("train"));
  const JobRecord run = Claim(store_.get());
  ASSERT_TRUE(store_->Finish(Succeeded(run), run.lease_epoch, big).ok());
  // One stored copy for the two jobs that made the same bytes.
  absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(TargetFor(db_));
  ASSERT_TRUE(conn.ok());
  EXPECT_EQ((*conn)->Exec("SELECT count(*) FROM artifacts")->int64(0, 0), 1);

  const ArtifactStore& artifacts = *store_->artifacts();
  EXPECT_EQ(*artifacts.Size(a.id), static_cast<int64_t>(big.size()));
  std::string streamed;
  for (int64_t offset = 0;; offset += 1 << 20) {
    absl::StatusOr<std::string> chunk = artifacts.ReadRange(a.id, offset, 1 << 20);
    ASSERT_TRUE(chunk.ok()) << chunk.status();
    if (chunk->empty()) break;
    streamed += *chunk;
  }
  EXPECT_EQ(streamed, big);
  EXPECT_EQ(*artifacts.ReadBytes(run.id), big);

  ASSERT_TRUE(store_->Delete(a.id).ok());
  EXPECT_EQ(artifacts.ReadBytes(a.id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(*artifacts.ReadBytes(run.id), big);  // still the other job's
  ASSERT_TRUE(store_->Delete(run.id).ok());
  EXPECT_EQ((*conn)->Exec("SELECT count(*) FROM artifacts")->int64(0, 0), 0);
}

// Issue 15: a damaged artifact was served as if intact.
TEST_F(PgJobStoreTest, ADamagedArtifactIsDataLossNamingItsJob) {
  const JobRecord a = Insert(NewJob("train", v1::SUCCEEDED), {}, std::string("teacher bytes"));
  absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(TargetFor(db_));
  ASSERT_TRUE(conn.ok());
  ASSERT_TRUE((*conn)->Exec("UPDATE artifacts SET data = 'teacher bytez'::bytea").ok());
  const ArtifactStore& artifacts = *store_->artifacts();
  absl::StatusOr<std::string> read = artifacts.ReadBytes(a.id);
  EXPECT_EQ(read.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(read.status().message().find(a.id), std::string::npos) << read.status();
  EXPECT_EQ(artifacts.ReadRange(a.id, 0, 4).status().code(), absl::StatusCode::kDataLoss);
}

// xrld --check --store: every problem named, nothing changed.
TEST_F(PgJobStoreTest, CheckReadOnlyNamesDamagedRowsAndArtifactsAndChangesNothing) {
  const JobRecord good = Insert(NewJob("train", v1::SUCCEEDED), {}, std::string("teacher"));
  const JobRecord damaged = Insert(NewJob("collect", v1::SUCCEEDED), {}, std::string("dataset"));
  const JobRecord bad_row = Insert(NewJob("train", v1::SUCCEEDED), {}, std::string("other"));
  Insert(NewJob("evaluate", v1::SUCCEEDED));  // evaluations store no artifact
  absl::StatusOr<DataDirReport> clean = PgJobStore::CheckReadOnly(TargetFor(db_));
  ASSERT_TRUE(clean.ok()) << clean.status();
  EXPECT_TRUE(clean->problems.empty()) << ::testing::PrintToString(clean->problems);
  EXPECT_EQ(clean->jobs, 4);
  EXPECT_EQ(clean->artifacts, 3);

  ASSERT_TRUE(
      Sql("UPDATE artifacts SET data = 'datasez'::bytea WHERE data = 'dataset'::bytea").ok());
  ASSERT_TRUE(Sql(absl::StrCat("UPDATE jobs SET state = 99 WHERE id = '", bad_row.id, "'")).ok());
  ASSERT_TRUE(Sql("INSERT INTO artifacts (sha256, size, data) VALUES (sha256('x'::bytea), 1, "
                  "'x'::bytea)")
                  .ok());
  const std::string digest_sql =
      "SELECT md5(string_agg(t::text, ',' ORDER BY t::text)) FROM (SELECT j::text AS t FROM jobs "
      "j UNION ALL SELECT a::text FROM artifacts a) s";
  absl::StatusOr<std::unique_ptr<PgConnection>> conn = PgConnection::Open(TargetFor(db_));
  ASSERT_TRUE(conn.ok());
  const std::string before = (*conn)->Exec(digest_sql)->text(0, 0);
  absl::StatusOr<DataDirReport> report = PgJobStore::CheckReadOnly(TargetFor(db_));
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ((*conn)->Exec(digest_sql)->text(0, 0), before);
  ASSERT_EQ(report->problems.size(), 3u) << ::testing::PrintToString(report->problems);
  EXPECT_THAT(report->problems[0], HasSubstr(absl::StrCat("job ", damaged.id,
                                                          " (collect, SUCCEEDED): its artifact is "
                                                          "damaged")));
  EXPECT_THAT(report->problems[1], HasSubstr(absl::StrCat("job ", bad_row.id, ": damaged row: ")));
  EXPECT_THAT(report->problems[1], HasSubstr("unknown state 99"));
  EXPECT_THAT(report->problems[2], HasSubstr(": orphan: no job refers to it"));
  EXPECT_EQ(Stored(good.id).state, v1::SUCCEEDED);
}

// A checkpoint belongs to the job's current run, survives a lapsed lease for the next run to
// resume from, is verified on read, and goes with the job's end.
TEST_F(PgJobStoreTest, CheckpointsAreFencedSurviveALapsedLeaseAndGoWithTheEnd) {
  const std::string id = Insert(NewJob("train")).id;
  EXPECT_FALSE(store_->LoadCheckpoint(id)->has_value());
  const JobRecord first = Claim(store_.get());
  ASSERT_TRUE(store_->SaveCheckpoint(id, first.lease_epoch, std::string("one\0", 4)).ok());
  ASSERT_TRUE(store_->SaveCheckpoint(id, first.lease_epoch, "two").ok());
  EXPECT_EQ(**store_->LoadCheckpoint(id), "two");
  std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));
  ASSERT_EQ(*store_->ReapExpired(3), 1);
  // Another replica's run resumes from it; the stale run can no longer replace it.
  std::unique_ptr<PgJobStore> other = Open();
  const JobRecord second = Claim(other.get());
  EXPECT_EQ(**other->LoadCheckpoint(id), "two");
  EXPECT_EQ(store_->SaveCheckpoint(id, first.lease_epoch, "stale").code(),
            absl::StatusCode::kAborted);
  ASSERT_TRUE(other->SaveCheckpoint(id, second.lease_epoch, "three").ok());
  ASSERT_TRUE(Sql("UPDATE checkpoints SET data = 'thref'::bytea").ok());
  EXPECT_EQ(store_->LoadCheckpoint(id).status().code(), absl::StatusCode::kDataLoss);
  ASSERT_TRUE(other->SaveCheckpoint(id, second.lease_epoch, "four").ok());
  ASSERT_TRUE(other->Finish(Succeeded(second), second.lease_epoch, "teacher").ok());
  EXPECT_FALSE(store_->LoadCheckpoint(id)->has_value());
  EXPECT_EQ(other->SaveCheckpoint(id, second.lease_epoch, "late").code(),
            absl::StatusCode::kAborted);
}

TEST_F(PgJobStoreTest, ANewerSchemaIsRefusedAndAMissingServerIsUnavailable) {
  ASSERT_TRUE(Sql("INSERT INTO schema_version (version) VALUES (99)").ok());
  PgStoreOptions options;
  options.target = TargetFor(db_);
  absl::StatusOr<std::unique_ptr<PgJobStore>> newer = PgJobStore::Open(options);
  EXPECT_EQ(newer.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(newer.status().message()), HasSubstr("upgrade xrld"));

  options.target = {"postgresql://nobody@/xrl?host=/nonexistent-socket-dir", "s3cret"};
  absl::StatusOr<std::unique_ptr<PgJobStore>> missing = PgJobStore::Open(options);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(std::string(missing.status().message()), ::testing::Not(HasSubstr("s3cret")));
  const PgTarget with_password{"postgresql://u:pw@h:5/db", std::nullopt};
  EXPECT_EQ(with_password.Redacted(), "postgresql://u@h:5/db");
}

// Issue 25 item 3: a cancel of a RUNNING job, then its server killed: the lapsed lease used to
// put the job back in the queue (and the next claim cleared the mark). It ends CANCELLED, by the
// reaper, by an orderly hand-back, and by RequeueRunning alike.
TEST_F(PgJobStoreTest, ACancelOfARunningJobSurvivesItsServersDeath) {
  const std::string killed = Insert(NewJob("train")).id;
  const JobRecord run = Claim(store_.get());
  ASSERT_TRUE(store_->SaveCheckpoint(killed, run.lease_epoch, "half a training").ok());
  EXPECT_EQ(store_->Cancel(killed)->state, v1::RUNNING);
  std::this_thread::sleep_for(kTtl + std::chrono::milliseconds(100));  // no renewals: it died
  EXPECT_EQ(*store_->ReapExpired(3), 1);
  const JobRecord reaped = Stored(killed);
  EXPECT_EQ(reaped.state, v1::CANCELLED);
  EXPECT_EQ(reaped.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_THAT(reaped.error, HasSubstr("cancelled while running"));
  EXPECT_GT(reaped.end_time_ms, 0);
  EXPECT_FALSE(store_->ClaimNext({"train"}, "x")->has_value());

  const std::string released = Insert(NewJob("train")).id;
  const JobRecord second = Claim(store_.get());
  ASSERT_EQ(store_->Cancel(released)->state, v1::RUNNING);
  ASSERT_TRUE(store_->Release(released, second.lease_epoch).ok());
  EXPECT_EQ(Stored(released).state, v1::CANCELLED);

  const std::string requeued = Insert(NewJob("train")).id;
  const std::string untouched = Insert(NewJob("train")).id;
  Claim(store_.get());
  Claim(store_.get());
  ASSERT_EQ(store_->Cancel(requeued)->state, v1::RUNNING);
  EXPECT_EQ(*store_->RequeueRunning(), 1);
  EXPECT_EQ(Stored(requeued).state, v1::CANCELLED);
  EXPECT_EQ(Stored(untouched).state, v1::QUEUED);
}

// Issue 25 "also open": --check --store looked at rows and artifacts but not at who may read them.
TEST_F(PgJobStoreTest, CheckReadOnlyNamesTablesThatPublicMayRead) {
  ASSERT_TRUE(Sql("GRANT SELECT, UPDATE ON jobs TO PUBLIC").ok());
  absl::StatusOr<DataDirReport> report = PgJobStore::CheckReadOnly(TargetFor(db_));
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->problems.size(), 1u) << ::testing::PrintToString(report->problems);
  EXPECT_EQ(report->problems[0],
            "table jobs: PUBLIC may SELECT, UPDATE (REVOKE ALL ON jobs FROM PUBLIC)");
  ASSERT_TRUE(Sql("REVOKE ALL ON jobs FROM PUBLIC").ok());
  EXPECT_TRUE(PgJobStore::CheckReadOnly(TargetFor(db_))->problems.empty());
}

// Issue 25 item 9: a SUCCEEDED child of a running pipeline could be deleted under it.
TEST_F(PgJobStoreTest, AChildOfAnUnfinishedPipelineCannotBeDeleted) {
  const std::string pipeline = Insert(NewJob("pipeline")).id;
  JobRecord run = Claim(store_.get(), {"pipeline"});
  const std::string child = Insert(NewJob("train", v1::SUCCEEDED, pipeline)).id;
  const absl::Status refused = store_->Delete(child);
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("child of pipeline " + pipeline));
  run.state = v1::FAILED;
  run.error = "stopped";
  ++run.version;
  ASSERT_TRUE(store_->Finish(run, run.lease_epoch, std::nullopt).ok());
  EXPECT_TRUE(store_->Delete(child).ok());
}

}  // namespace
}  // namespace xrl::server
