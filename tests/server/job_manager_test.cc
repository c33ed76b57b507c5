// The job manager over the real SQLite store, with small fake kinds registered under the real
// kind names (a kind is a JobSpec case).
#include "server/job_manager.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::AwaitDone;
using testing::AwaitTrue;
using testing::FakeKind;
using testing::Gate;
using ::testing::HasSubstr;
using testing::ProtoEquals;
using testing::TestManagerOptions;
using testing::TrainSpec;

v1::JobResult TrainResultOf(const JobRecord& job, int64_t timesteps) {
  v1::JobResult result;
  result.mutable_train()->set_teacher(job.id);
  result.mutable_train()->set_timesteps(timesteps);
  return result;
}

v1::JobMetrics TrainMetricsOf(int64_t timesteps) {
  v1::JobMetrics metrics;
  metrics.mutable_train()->set_timesteps(timesteps);
  return metrics;
}

// A fake "train" kind: records the seeds in the order it ran them, reports half way and returns
// timesteps = 2 * seed.
struct Recorder {
  std::mutex mu;
  std::vector<uint64_t> order;
  JobKind Kind() {
    return FakeKind("train", [this](const JobRecord& job, JobContext& ctx) {
      const uint64_t seed = job.spec.train().seed();
      ctx.report(0.5, TrainMetricsOf(static_cast<int64_t>(seed)));
      {
        std::lock_guard<std::mutex> lock(mu);
        order.push_back(seed);
      }
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 2 * static_cast<int64_t>(seed)));
    });
  }
};

// A fake kind that waits at the gate (CancelledError when cancelled first) and then succeeds;
// with `ignore_cancel` it waits for the gate only.
struct Blocker {
  Gate gate;
  std::atomic<int> started{0};
  bool ignore_cancel = false;
  JobKind Kind(const std::string& name = "train") {
    return FakeKind(name, [this](const JobRecord& job, JobContext& ctx) {
      ++started;
      util::CancelToken never;
      if (!gate.Wait(ignore_cancel ? never : ctx.cancel)) {
        return absl::StatusOr<v1::JobResult>(absl::CancelledError("stopped"));
      }
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
    });
  }
};

class JobManagerTest : public testing::JobTest {
 protected:
  JobRecord Submit(const v1::JobSpec& spec) {
    absl::StatusOr<JobRecord> job = manager().Submit(spec);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : JobRecord{};
  }
  size_t Count() {
    JobFilter all;
    all.limit = 1000;
    return store_->List(all)->jobs.size();
  }
};

JobManagerOptions OneWorker() {
  JobManagerOptions options = TestManagerOptions();
  options.workers = 1;
  return options;
}

// Process CPU time (user + system) so far, in seconds.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Issue 25, defect 1: over a private (SQLite) store the keeper thread woke at once forever (the
// reap deadline was never advanced), burning most of a core with no job at all.
TEST_F(JobManagerTest, AnIdleManagerCostsNoCpu) {
  JobManagerOptions options;  // the server's defaults: 1 s queue polls, 10 s renewals
  Recorder recorder;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(recorder.Kind()); }, options);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double before = ProcessCpuSeconds();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const double used = ProcessCpuSeconds() - before;
  // Polling the queue once a second per worker costs microseconds; the busy keeper cost ~2 s.
  EXPECT_LT(used, 0.25) << "an idle manager used " << used << " CPU seconds in 3 s";
}

TEST_F(JobManagerTest, RunsJobsInSubmissionOrderAndStoresTheirResults) {
  Recorder recorder;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(recorder.Kind()); }, OneWorker());
  std::vector<std::string> ids;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const JobRecord job = Submit(TrainSpec(seed));
    EXPECT_EQ(job.state, v1::QUEUED);
    EXPECT_EQ(job.kind, JobKindId::kTrain);
    EXPECT_GT(job.create_time_ms, 0);
    ids.push_back(job.id);
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    const JobRecord job = AwaitDone(manager(), ids[i]);
    EXPECT_EQ(job.state, v1::SUCCEEDED);
    EXPECT_EQ(job.progress, 1.0);
    EXPECT_TRUE(job.error.empty());
    EXPECT_EQ(job.error_code, 0);
    EXPECT_EQ(job.result.train().teacher(), job.id);
    EXPECT_EQ(job.result.train().timesteps(), 2 * static_cast<int64_t>(i + 1));
    EXPECT_EQ(job.metrics.train().timesteps(), static_cast<int64_t>(i + 1));  // the last report
    EXPECT_GE(job.end_time_ms, job.start_time_ms);
    EXPECT_GE(job.start_time_ms, job.create_time_ms);
    // Durable: the store has the final record.
    const JobRecord stored = *store_->Get(ids[i], /*full=*/true);
    EXPECT_EQ(stored.state, v1::SUCCEEDED);
    EXPECT_TRUE(ProtoEquals(stored.result, job.result));
    EXPECT_EQ(stored.version, job.version);
  }
  EXPECT_EQ(recorder.order, (std::vector<uint64_t>{1, 2, 3, 4}));
  JobFilter filter;
  const JobPage page = *manager().List(filter);
  ASSERT_EQ(page.jobs.size(), 4u);
  for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(page.jobs[i].id, ids[i]);
}

TEST_F(JobManagerTest, FailuresBecomeFailedJobsWithTheCodeAndMessage) {
  const auto manager_scope = StartManager([](JobKindRegistry* kinds, JobManager*) {
    kinds->Add(FakeKind("train", [](const JobRecord&, JobContext&) {
      return absl::StatusOr<v1::JobResult>(absl::NotFoundError("teacher: gone"));
    }));
    kinds->Add(
        FakeKind("collect", [](const JobRecord&, JobContext&) -> absl::StatusOr<v1::JobResult> {
          throw std::runtime_error("out of cheese");
        }));
  });
  const JobRecord failed = AwaitDone(manager(), Submit(TrainSpec(1)).id);
  EXPECT_EQ(failed.state, v1::FAILED);
  EXPECT_EQ(failed.error_code, static_cast<int>(absl::StatusCode::kNotFound));
  EXPECT_EQ(failed.error, "teacher: gone");
  EXPECT_EQ(failed.result.kind_case(), v1::JobResult::KIND_NOT_SET);
  EXPECT_GT(failed.end_time_ms, 0);
  EXPECT_EQ(store_->Get(failed.id, true)->state, v1::FAILED);

  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher(failed.id);
  const JobRecord crashed = AwaitDone(manager(), Submit(collect).id);
  EXPECT_EQ(crashed.state, v1::FAILED);
  EXPECT_EQ(crashed.error_code, static_cast<int>(absl::StatusCode::kInternal));
  EXPECT_THAT(crashed.error, HasSubstr("out of cheese"));
}

TEST_F(JobManagerTest, CancelsQueuedAndRunningJobs) {
  Blocker blocker;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); }, OneWorker());
  const std::string running = Submit(TrainSpec(1)).id;
  const std::string queued = Submit(TrainSpec(2)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));

  const JobRecord cancelled = *manager().Cancel(queued);
  EXPECT_EQ(cancelled.state, v1::CANCELLED);
  EXPECT_EQ(cancelled.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_TRUE(cancelled.done());

  // A running job is asked to stop: still RUNNING in the reply, CANCELLED soon after.
  const auto t0 = std::chrono::steady_clock::now();
  const absl::StatusOr<JobRecord> asked = manager().Cancel(running);
  ASSERT_TRUE(asked.ok()) << asked.status();
  EXPECT_EQ(asked->state, v1::RUNNING);
  const JobRecord stopped = AwaitDone(manager(), running);
  EXPECT_EQ(stopped.state, v1::CANCELLED);
  EXPECT_EQ(stopped.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_FALSE(stopped.error.empty());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(store_->Get(running, true)->state, v1::CANCELLED);
  EXPECT_EQ(blocker.started.load(), 1);  // the cancelled queued job never ran

  // Cancelling a finished job changes nothing.
  const JobRecord again = *manager().Cancel(running);
  EXPECT_EQ(again.state, v1::CANCELLED);
  EXPECT_EQ(again.version, stopped.version);
  EXPECT_EQ(manager().Cancel(queued)->version, cancelled.version);
}

// Issue 25 item 9: a cancel acknowledged during a collect's artifact phase (a run that no longer
// looks at its token) ended SUCCEEDED seconds later. An acknowledged cancel is honoured.
TEST_F(JobManagerTest, ACancelAcknowledgedBeforeTheRunEndsIsHonouredEvenIfTheRunSucceeds) {
  Blocker blocker;
  blocker.ignore_cancel = true;
  const auto manager_scope =
      StartManager([&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); });
  const std::string id = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  ASSERT_EQ(manager().Cancel(id)->state, v1::RUNNING);
  blocker.gate.Open();
  const JobRecord done = AwaitDone(manager(), id);
  EXPECT_EQ(done.state, v1::CANCELLED);
  EXPECT_EQ(done.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_EQ(artifacts_->ReadBytes(id).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(JobManagerTest, ShutdownLeavesRunningJobsRunningAndARestartRunsThemAgain) {
  Blocker blocker;
  Recorder rerun;  // the kind after the restart
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); }, OneWorker());
  const std::string interrupted = Submit(TrainSpec(1)).id;
  const std::string waiting = Submit(TrainSpec(2)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  manager().Shutdown();
  EXPECT_EQ(store_->Get(interrupted, true)->state, v1::RUNNING);
  EXPECT_EQ(store_->Get(waiting, true)->state, v1::QUEUED);
  // A stopped manager cancels nothing: the jobs are to run again.
  EXPECT_EQ(manager().Cancel(waiting).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(store_->Get(waiting, true)->state, v1::QUEUED);

  Restart([&](JobKindRegistry* kinds, JobManager*) { kinds->Add(rerun.Kind()); });
  const JobRecord first = AwaitDone(manager(), interrupted);
  EXPECT_EQ(first.state, v1::SUCCEEDED);
  EXPECT_EQ(first.result.train().timesteps(), 2);  // run by the new kinds
  EXPECT_EQ(first.lease_epoch, 2);                 // its second run
  EXPECT_EQ(AwaitDone(manager(), waiting).state, v1::SUCCEEDED);
  EXPECT_EQ(rerun.order, (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(blocker.started.load(), 1);
  // New jobs continue the submission sequence.
  EXPECT_GT(Submit(TrainSpec(3)).sequence, store_->Get(waiting, false)->sequence);
}

// A cancel the manager accepted is not undone by a shutdown that interrupts the run before it
// noticed: the job ends CANCELLED instead of running again at the next start.
TEST_F(JobManagerTest, ACancelAcceptedBeforeAShutdownIsKept) {
  Gate gate;
  std::atomic<bool> started{false};
  const auto manager_scope = StartManager([&](JobKindRegistry* kinds, JobManager*) {
    kinds->Add(FakeKind("train", [&](const JobRecord& job, JobContext& ctx) {
      started = true;
      util::CancelToken never;
      gate.Wait(never);  // a slow step that checks the token only at its end
      if (ctx.cancel.cancelled()) return absl::StatusOr<v1::JobResult>(absl::CancelledError(""));
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
    }));
  });
  const std::string id = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return started.load(); }));
  ASSERT_EQ(manager().Cancel(id)->state, v1::RUNNING);  // accepted; the run will stop
  std::thread shutdown([&] { manager().Shutdown(); });
  // Once the manager is stopping, the run notices the cancel.
  EXPECT_TRUE(AwaitTrue(
      [&] { return manager().Cancel(id).status().code() == absl::StatusCode::kUnavailable; }));
  gate.Open();
  shutdown.join();
  EXPECT_EQ(store_->Get(id, false)->state, v1::CANCELLED);
}

// Issue 25 item 3: CancelJob of a RUNNING job answered OK, then a SIGKILL and a restart ran the
// job again. The run here ignores the token (a long step), the process "dies" (a new store on the
// same file, as the restarted xrld opens it), and the restart ends the job CANCELLED.
TEST_F(JobManagerTest, ACancelOfARunningJobSurvivesACrashAndTheRestartEndsItCancelled) {
  Blocker blocker;
  blocker.ignore_cancel = true;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); }, OneWorker());
  const std::string id = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  ASSERT_EQ(manager().Cancel(id)->state, v1::RUNNING);

  absl::StatusOr<std::unique_ptr<SqliteJobStore>> restarted =
      SqliteJobStore::Open(DbPath(), artifacts_.get());
  ASSERT_TRUE(restarted.ok()) << restarted.status();
  EXPECT_EQ(*(*restarted)->RequeueRunning(), 0);
  const JobRecord after = *(*restarted)->Get(id, /*full=*/true);
  EXPECT_EQ(after.state, v1::CANCELLED);
  EXPECT_EQ(after.error_code, static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_FALSE((*restarted)->ClaimNext({"train"}, "restarted")->has_value());
  blocker.gate.Open();  // the "dead" run ends; its late finish is fenced off
  EXPECT_TRUE(AwaitTrue([&] { return manager().Get(id)->state == v1::CANCELLED; }));
}

TEST_F(JobManagerTest, WatchersSeeEveryProgressReport) {
  // The run waits until the watcher has seen each report, so none can be missed.
  Gate watched;
  const auto manager_scope = StartManager([&](JobKindRegistry* kinds, JobManager*) {
    kinds->Add(FakeKind("train", [&](const JobRecord& job, JobContext& ctx) {
      for (int i = 1; i <= 3; ++i) {
        ctx.report(i / 4.0, TrainMetricsOf(i));
        if (!watched.WaitFor(i, ctx.cancel)) {
          return absl::StatusOr<v1::JobResult>(absl::CancelledError(""));
        }
      }
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 3));
    }));
  });
  JobRecord job = Submit(TrainSpec(1));
  std::vector<double> progress;
  std::vector<int64_t> versions = {job.version};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!job.done() && std::chrono::steady_clock::now() < deadline) {
    const absl::StatusOr<JobRecord> next =
        manager().WaitForChange(job.id, job.version, std::chrono::seconds(5));
    ASSERT_TRUE(next.ok()) << next.status();
    if (next->version == job.version) continue;  // timed out
    job = *next;
    versions.push_back(job.version);
    progress.push_back(job.progress);
    if (job.metrics.has_train()) watched.Raise(static_cast<int>(job.metrics.train().timesteps()));
  }
  ASSERT_TRUE(job.done());
  EXPECT_EQ(job.state, v1::SUCCEEDED);
  for (double p : {0.25, 0.5, 0.75, 1.0}) {
    EXPECT_NE(std::find(progress.begin(), progress.end(), p), progress.end()) << p;
  }
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_TRUE(std::adjacent_find(versions.begin(), versions.end(), std::greater_equal<>()) ==
              versions.end())
      << "versions must increase";
}

TEST_F(JobManagerTest, WaitForChangeReturnsAtTheTimeoutWhenNothingChanges) {
  Blocker blocker;
  const auto manager_scope =
      StartManager([&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); });
  const JobRecord job = Submit(TrainSpec(1));
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  const int64_t version = manager().Get(job.id)->version;
  const auto t0 = std::chrono::steady_clock::now();
  const JobRecord same = *manager().WaitForChange(job.id, version, std::chrono::milliseconds(100));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(100));
  EXPECT_EQ(same.version, version);
  EXPECT_EQ(manager()
                .WaitForChange("j0123456789abcdef", 0, std::chrono::milliseconds(10))
                .status()
                .code(),
            absl::StatusCode::kNotFound);
  blocker.gate.Open();
}

TEST_F(JobManagerTest, GetAndListOfALiveJobShowItsLatestProgress) {
  Gate gate;
  std::atomic<int> reported{0};
  JobManagerOptions options = TestManagerOptions();
  options.persist_interval = std::chrono::hours(1);  // nothing but state changes reach the store
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) {
        kinds->Add(FakeKind("train", [&](const JobRecord& job, JobContext& ctx) {
          ctx.report(0.5, TrainMetricsOf(42));
          ++reported;
          if (!gate.Wait(ctx.cancel))
            return absl::StatusOr<v1::JobResult>(absl::CancelledError(""));
          return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 42));
        }));
      },
      options);
  const std::string id = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return reported.load() == 1; }));

  const JobRecord live = *manager().Get(id, /*full=*/true);
  EXPECT_EQ(live.state, v1::RUNNING);
  EXPECT_EQ(live.progress, 0.5);
  EXPECT_EQ(live.metrics.train().timesteps(), 42);
  const JobRecord basic = *manager().Get(id, /*full=*/false);
  EXPECT_EQ(basic.progress, 0.5);
  EXPECT_EQ(basic.metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);
  // The store has not been told yet; the manager's reads are newer.
  const JobRecord stored = *store_->Get(id, true);
  EXPECT_EQ(stored.progress, 0.0);
  EXPECT_LT(stored.version, live.version);
  JobFilter filter;
  filter.full = true;
  JobPage page = *manager().List(filter);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].progress, 0.5);
  EXPECT_EQ(page.jobs[0].version, live.version);
  EXPECT_EQ(page.jobs[0].metrics.train().timesteps(), 42);
  filter.full = false;
  page = *manager().List(filter);
  EXPECT_EQ(page.jobs[0].progress, 0.5);
  EXPECT_EQ(page.jobs[0].metrics.kind_case(), v1::JobMetrics::KIND_NOT_SET);

  gate.Open();
  const JobRecord done = AwaitDone(manager(), id);
  EXPECT_EQ(done.state, v1::SUCCEEDED);
  EXPECT_EQ(store_->Get(id, true)->version, done.version);  // the end always reaches the store
}

// The real store, except that Finish() can be held just after it has committed (while the
// manager still has the run's live record).
class PausingStore final : public JobStore {
 public:
  explicit PausingStore(JobStore* store) : store_(store) {}
  std::atomic<bool> hold{false};
  std::atomic<bool> committed{false};  // a held Finish() has committed
  Gate release;                        // a held Finish() returns once this opens

  absl::StatusOr<JobRecord> Insert(JobRecord job, const std::vector<std::string>& refs,
                                   int max_queued,
                                   const std::optional<std::string>& artifact) override {
    return store_->Insert(std::move(job), refs, max_queued, artifact);
  }
  absl::StatusOr<JobRecord> Get(const std::string& id, bool full) override {
    return store_->Get(id, full);
  }
  absl::StatusOr<JobPage> List(const JobFilter& filter) override { return store_->List(filter); }
  absl::StatusOr<std::optional<JobRecord>> ClaimNext(const std::vector<std::string>& kinds,
                                                     const std::string& owner) override {
    if (fail_claims.load()) return absl::UnavailableError("the database is down");
    return store_->ClaimNext(kinds, owner);
  }
  std::atomic<bool> fail_claims{false};
  absl::StatusOr<bool> Renew(const std::string& id, int64_t epoch) override {
    return store_->Renew(id, epoch);
  }
  absl::Status SaveProgress(const JobRecord& job, int64_t epoch) override {
    return store_->SaveProgress(job, epoch);
  }
  absl::Status Finish(const JobRecord& job, int64_t epoch,
                      const std::optional<std::string>& artifact) override {
    absl::Status s = store_->Finish(job, epoch, artifact);
    if (hold.load()) {
      committed = true;
      util::CancelToken never;
      release.Wait(never);
    }
    return s;
  }
  absl::StatusOr<JobRecord> Cancel(const std::string& id) override { return store_->Cancel(id); }
  absl::StatusOr<int> RequeueRunning() override { return store_->RequeueRunning(); }
  absl::Status Delete(const std::string& id) override { return store_->Delete(id); }
  absl::Status SaveCheckpoint(const std::string& id, int64_t epoch,
                              const std::string& bytes) override {
    return store_->SaveCheckpoint(id, epoch, bytes);
  }
  absl::StatusOr<std::optional<std::string>> LoadCheckpoint(const std::string& id) override {
    return store_->LoadCheckpoint(id);
  }

 private:
  JobStore* store_;
};

// Issue 25 "also open": while PostgreSQL was down every worker logged every failed claim on every
// poll. One line reports the failure (more only every 30 s, with a count), one the recovery.
TEST_F(JobManagerTest, FailedClaimsAreLoggedOnceNotOnEveryPoll) {
  std::ostringstream log;  // read only once the manager has stopped
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log);
  spdlog::default_logger()->sinks().push_back(sink);
  PausingStore pausing(store_.get());
  pausing.fail_claims = true;
  {
    const auto manager_scope = StartManager(
        [](JobKindRegistry* kinds, JobManager*) {
          kinds->Add(FakeKind("train", [](const JobRecord& job, JobContext&) {
            return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
          }));
        },
        TestManagerOptions(), &pausing);
    const std::string id = Submit(TrainSpec(1)).id;
    std::this_thread::sleep_for(std::chrono::milliseconds(600));  // ~30 polls of 4 workers
    pausing.fail_claims = false;
    EXPECT_EQ(AwaitDone(manager(), id).state, v1::SUCCEEDED);  // claimed once it works again
  }
  spdlog::default_logger()->sinks().pop_back();
  const std::string text = log.str();
  EXPECT_NE(text.find("claiming jobs works again after"), std::string::npos) << text;
  size_t failures = 0;
  for (size_t at = text.find("claiming a job:"); at != std::string::npos;
       at = text.find("claiming a job:", at + 1)) {
    ++failures;
  }
  EXPECT_EQ(failures, 1u) << text;
  EXPECT_NE(text.find("the database is down"), std::string::npos) << text;
}

// Once a reader has seen a job SUCCEEDED, no read shows it RUNNING again: not the manager's Get,
// nor a validation that looks the job up (a pipeline resumed after a restart lists its children,
// then validates the next child against them).
TEST_F(JobManagerTest, AFinishedJobIsNeverReadAsRunningAgain) {
  PausingStore pausing(store_.get());
  const auto manager_scope = StartManager(
      [](JobKindRegistry* kinds, JobManager*) {
        kinds->Add(FakeKind("train", [](const JobRecord& job, JobContext&) {
          return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
        }));
        JobKind collect = FakeKind("collect", [](const JobRecord& job, JobContext&) {
          return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
        });
        collect.validate = [](const v1::JobSpec& spec,
                              const JobLookup& lookup) -> absl::StatusOr<ValidatedSpec> {
          absl::StatusOr<JobRecord> teacher = lookup(spec.collect().teacher());
          if (!teacher.ok()) return teacher.status();
          if (teacher->state != v1::SUCCEEDED) {
            return absl::FailedPreconditionError(
                absl::StrCat("collect.teacher: ", JobStateName(teacher->state)));
          }
          return ValidatedSpec{spec, {spec.collect().teacher()}};
        };
        kinds->Add(collect);
      },
      TestManagerOptions(), &pausing);
  // However the test ends, the held Finish() returns before the manager is stopped.
  const absl::Cleanup release = [&] {
    pausing.hold = false;
    pausing.release.Open();
  };
  pausing.hold = true;
  const std::string id = Submit(TrainSpec(1)).id;
  // Committed; the manager has not let go of the run yet.
  ASSERT_TRUE(AwaitTrue([&] { return pausing.committed.load(); }));

  // Readers on another thread: they may wait until the end is recorded (then they read it), but
  // must not read RUNNING.
  v1::JobState listed = v1::JOB_STATE_UNSPECIFIED;
  v1::JobState got = v1::JOB_STATE_UNSPECIFIED;
  absl::Status validated;
  std::atomic<bool> read{false};
  std::thread reader([&] {
    const absl::StatusOr<JobPage> page = manager().List(JobFilter{});
    if (page.ok() && page->jobs.size() == 1) listed = page->jobs[0].state;
    const absl::StatusOr<JobRecord> job = manager().Get(id);
    if (job.ok()) got = job->state;
    v1::JobSpec collect;
    collect.mutable_collect()->set_teacher(id);
    validated = manager().Validate(collect).status();
    read = true;
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!read.load() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  pausing.release.Open();
  reader.join();
  EXPECT_EQ(listed, v1::SUCCEEDED);  // what a ListJobs caller sees
  EXPECT_EQ(got, v1::SUCCEEDED);
  EXPECT_TRUE(validated.ok()) << validated;
  EXPECT_EQ(AwaitDone(manager(), id).state, v1::SUCCEEDED);
}

TEST_F(JobManagerTest, FinishedJobsAreReadFromTheStoreOnly) {
  Recorder recorder;
  const auto manager_scope =
      StartManager([&](JobKindRegistry* kinds, JobManager*) { kinds->Add(recorder.Kind()); });
  std::vector<JobRecord> jobs;
  for (uint64_t seed = 1; seed <= 20; ++seed) jobs.push_back(Submit(TrainSpec(seed)));
  for (JobRecord& job : jobs) job = AwaitDone(manager(), job.id);

  // A new manager on the reopened file reads the same jobs.
  Restart();
  for (const JobRecord& job : jobs) {
    const JobRecord again = *manager().Get(job.id);
    EXPECT_EQ(again.state, v1::SUCCEEDED);
    EXPECT_EQ(again.version, job.version);
    EXPECT_TRUE(ProtoEquals(again.result, job.result));
  }
  EXPECT_EQ(recorder.order.size(), 20u);  // none ran again
  // The manager keeps no copy of a finished job: one removed behind its back is gone.
  for (const JobRecord& job : jobs) {
    ASSERT_TRUE(store_->Delete(job.id).ok());
    EXPECT_EQ(manager().Get(job.id).status().code(), absl::StatusCode::kNotFound);
  }
  EXPECT_TRUE(manager().List(JobFilter{})->jobs.empty());
}

TEST_F(JobManagerTest, CoordinatorKindsRunBesideComputeKinds) {
  Blocker blocker;
  std::atomic<bool> coordinating{false};
  // One worker, busy with a blocked train job: the pipeline still runs, and its child runs once
  // the worker is free.
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager* m) {
        kinds->Add(FakeKind("train", [&](const JobRecord& job, JobContext& ctx) {
          if (job.spec.train().seed() == 0) {
            ++blocker.started;
            if (!blocker.gate.Wait(ctx.cancel)) {
              return absl::StatusOr<v1::JobResult>(absl::CancelledError(""));
            }
          }
          return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 7));
        }));
        kinds->Add(FakeKind(
            "pipeline",
            [&, m](const JobRecord& job, JobContext& ctx) -> absl::StatusOr<v1::JobResult> {
              coordinating = true;
              absl::StatusOr<JobRecord> child = m->Submit(TrainSpec(5), job.id);
              if (!child.ok()) return child.status();
              int64_t seen = m->ChangeCount();
              while (!m->Get(child->id)->done()) {
                if (ctx.cancel.cancelled()) return absl::CancelledError("");
                seen = m->WaitForAnyChange(seen, std::chrono::milliseconds(100));
              }
              v1::JobResult result;
              result.mutable_pipeline()->set_report(job.id);
              v1::PipelineChild* c = result.mutable_pipeline()->add_children();
              c->set_id(child->id);
              c->set_state(m->Get(child->id)->state);
              return result;
            },
            /*coordinator=*/true));
      },
      OneWorker());
  const std::string busy = Submit(TrainSpec(0)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  v1::JobSpec spec;
  spec.mutable_pipeline()->add_env_ids("CartPole-v1");
  const std::string pipeline = Submit(spec).id;
  ASSERT_TRUE(AwaitTrue([&] { return coordinating.load(); }));
  EXPECT_EQ(manager().Get(pipeline)->state, v1::RUNNING);
  EXPECT_EQ(manager().Get(busy)->state, v1::RUNNING);

  blocker.gate.Open();
  const JobRecord done = AwaitDone(manager(), pipeline);
  ASSERT_EQ(done.state, v1::SUCCEEDED) << done.error;
  ASSERT_EQ(done.result.pipeline().children_size(), 1);
  EXPECT_EQ(done.result.pipeline().children(0).state(), v1::SUCCEEDED);
  JobFilter children;
  children.parent = pipeline;
  const JobPage page = *manager().List(children);
  ASSERT_EQ(page.jobs.size(), 1u);
  EXPECT_EQ(page.jobs[0].id, done.result.pipeline().children(0).id());
  EXPECT_EQ(store_->Get(page.jobs[0].id, false)->parent, pipeline);  // persisted
  EXPECT_TRUE(manager().Get(busy)->parent.empty());
}

TEST_F(JobManagerTest, TheQueueLimitRefusesFurtherJobs) {
  Blocker blocker;
  JobManagerOptions options = OneWorker();
  options.max_queued = 2;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(blocker.Kind()); }, options);
  const std::string running = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return blocker.started.load() == 1; }));
  const std::string queued = Submit(TrainSpec(2)).id;
  Submit(TrainSpec(3));
  const absl::StatusOr<JobRecord> full = manager().Submit(TrainSpec(4));
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(Count(), 3u);
  ASSERT_TRUE(manager().Cancel(queued).ok());
  EXPECT_TRUE(manager().Submit(TrainSpec(4)).ok());

  EXPECT_EQ(manager().Delete(running).code(), absl::StatusCode::kFailedPrecondition);
  blocker.gate.Open();
  AwaitDone(manager(), running);
  EXPECT_TRUE(manager().Delete(running).ok());
  EXPECT_EQ(manager().Get(running).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(JobManagerTest, BadIdsAndSpecsAreRefused) {
  const auto manager_scope = StartManager([](JobKindRegistry* kinds, JobManager*) {
    kinds->Add(FakeKind("train", [](const JobRecord& job, JobContext&) {
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
    }));
    JobKind upload;
    upload.id = JobKindId::kUpload;
    kinds->Add(upload);
  });
  for (const char* bad : {"../../etc/passwd", "", "J0123456789abcdef"}) {
    EXPECT_EQ(manager().Get(bad).status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(manager().Cancel(bad).status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(manager().Delete(bad).code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  EXPECT_EQ(manager().Get("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager().Cancel("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager().Delete("j0123456789abcdef").code(), absl::StatusCode::kNotFound);

  // No kind set, a kind that is never submitted, a kind this server lacks.
  v1::JobSpec upload;
  upload.mutable_upload()->set_env_id("CartPole-v1");
  v1::JobSpec evaluate;
  evaluate.mutable_evaluate()->set_policy("j0123456789abcdef");
  for (const v1::JobSpec& spec : {v1::JobSpec(), upload, evaluate}) {
    const absl::StatusOr<JobRecord> refused = manager().Submit(spec);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument) << spec.DebugString();
    EXPECT_THAT(std::string(refused.status().message()), HasSubstr("spec")) << refused.status();
  }
  EXPECT_EQ(Count(), 0u);
}

TEST_F(JobManagerTest, ValidationDecidesWhatIsStoredAndWhatItRefersTo) {
  const auto manager_scope = StartManager([](JobKindRegistry* kinds, JobManager*) {
    kinds->Add(FakeKind("train", [](const JobRecord& job, JobContext&) {
      return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 1));
    }));
    JobKind collect = FakeKind("collect", [](const JobRecord& job, JobContext&) {
      v1::JobResult result;
      result.mutable_collect()->set_dataset(job.id);
      return absl::StatusOr<v1::JobResult>(result);
    });
    // Fills a default and names the teacher as a reference.
    collect.validate = [](const v1::JobSpec& spec,
                          const JobLookup& lookup) -> absl::StatusOr<ValidatedSpec> {
      if (spec.collect().teacher().empty()) {
        return absl::InvalidArgumentError("collect.teacher: required");
      }
      absl::StatusOr<JobRecord> teacher = lookup(spec.collect().teacher());
      if (!teacher.ok()) return teacher.status();
      ValidatedSpec out{spec, {spec.collect().teacher()}};
      out.spec.mutable_collect()->set_steps(10000);
      out.spec.mutable_collect()->set_env_id(teacher->spec.train().env_id());
      return out;
    };
    kinds->Add(collect);
  });
  v1::JobSpec collect;
  collect.mutable_collect();
  const absl::StatusOr<JobRecord> refused = manager().Submit(collect);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message(), "collect.teacher: required");
  collect.mutable_collect()->set_teacher("j0123456789abcdef");
  EXPECT_EQ(manager().Submit(collect).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(Count(), 0u);

  const JobRecord teacher = AwaitDone(manager(), Submit(TrainSpec(1, 0, "Acrobot-v1")).id);
  collect.mutable_collect()->set_teacher(teacher.id);
  const JobRecord dataset = Submit(collect);
  EXPECT_EQ(dataset.spec.collect().steps(), 10000);  // the normalised spec is stored
  EXPECT_EQ(dataset.spec.collect().env_id(), "Acrobot-v1");
  EXPECT_EQ(store_->Get(dataset.id, false)->spec.collect().steps(), 10000);
  AwaitDone(manager(), dataset.id);
  // The reference holds the teacher until its user is gone.
  EXPECT_EQ(manager().Delete(teacher.id).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(manager().Delete(dataset.id).ok());
  EXPECT_TRUE(manager().Delete(teacher.id).ok());
}

TEST_F(JobManagerTest, ARunThatLostItsClaimStopsAndItsWritesAreRefused) {
  Gate gate;
  std::atomic<bool> started{false};
  std::atomic<bool> saw_cancel{false};
  std::atomic<bool> returned{false};
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) {
        kinds->Add(FakeKind("train", [&](const JobRecord& job, JobContext& ctx) {
          ctx.report(0.1, TrainMetricsOf(1));
          started = true;
          util::CancelToken never;
          gate.Wait(never);
          ctx.report(0.9, TrainMetricsOf(9));  // refused: the job is another run's now
          saw_cancel = ctx.cancel.cancelled();
          returned = true;
          return absl::StatusOr<v1::JobResult>(TrainResultOf(job, 9));
        }));
      },
      OneWorker());
  const std::string id = Submit(TrainSpec(1)).id;
  ASSERT_TRUE(AwaitTrue([&] { return started.load(); }));
  // Another server takes the job over (its only worker is busy, so this one cannot).
  ASSERT_EQ(*store_->RequeueRunning(), 1);
  const absl::StatusOr<std::optional<JobRecord>> other = store_->ClaimNext({"train"}, "other");
  ASSERT_TRUE(other.ok() && other->has_value());
  const JobRecord taken = **other;
  EXPECT_EQ(taken.lease_epoch, 2);

  gate.Open();
  ASSERT_TRUE(AwaitTrue([&] { return returned.load(); }));
  EXPECT_TRUE(saw_cancel.load());
  // Once this manager lets go, reads come from the store: the other run's record, untouched.
  ASSERT_TRUE(AwaitTrue([&] { return manager().Get(id)->lease_epoch == 2; }));
  const JobRecord now = *store_->Get(id, true);
  EXPECT_EQ(now.state, v1::RUNNING);
  EXPECT_EQ(now.version, taken.version);
  EXPECT_EQ(now.progress, 0.0);
  EXPECT_EQ(now.result.kind_case(), v1::JobResult::KIND_NOT_SET);
}

TEST_F(JobManagerTest, AddFinishedRecordsAnUploadOrNothing) {
  const auto manager_scope = StartManager([](JobKindRegistry* kinds, JobManager*) {
    JobKind upload;
    upload.id = JobKindId::kUpload;
    kinds->Add(upload);
  });
  v1::JobSpec spec;
  spec.mutable_upload()->set_env_id("CartPole-v1");
  spec.mutable_upload()->set_bytes(12);
  std::string artifact_id;
  const int64_t changes = manager().ChangeCount();
  const absl::StatusOr<JobRecord> added =
      manager().AddFinished(spec, [&](const std::string& id) -> absl::StatusOr<JobOutput> {
        artifact_id = id;
        v1::JobResult result;
        result.mutable_upload()->set_dataset(id);
        result.mutable_upload()->set_rows(3);
        return result;
      });
  ASSERT_TRUE(added.ok()) << added.status();
  EXPECT_EQ(added->id, artifact_id);
  EXPECT_TRUE(ValidateJobId(added->id).ok());
  EXPECT_GT(manager().ChangeCount(), changes);
  const JobRecord stored = *manager().Get(added->id);
  EXPECT_EQ(stored.kind, JobKindId::kUpload);
  EXPECT_EQ(stored.state, v1::SUCCEEDED);
  EXPECT_EQ(stored.progress, 1.0);
  EXPECT_EQ(stored.result.upload().rows(), 3);
  EXPECT_TRUE(ProtoEquals(stored.spec, spec));

  const absl::StatusOr<JobRecord> failed =
      manager().AddFinished(spec, [](const std::string&) -> absl::StatusOr<JobOutput> {
        return absl::InvalidArgumentError("line 3, column 2: not a number");
      });
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Count(), 1u);
}

// A "train" kind whose runs count themselves and return an artifact of `bytes` bytes; with
// `block_artifact` a run first puts a directory where its artifact file goes, so the store's
// write of it fails (as on a full disk) after the job's work is done.
struct ArtifactMaker {
  std::atomic<int> runs{0};
  size_t bytes = 16;
  bool block_artifact = false;
  std::filesystem::path artifact_dir;
  JobKind Kind() {
    JobKind kind = FakeKind("train", nullptr);
    kind.run = [this](const JobRecord& job, JobContext&) -> absl::StatusOr<JobOutput> {
      ++runs;
      if (block_artifact) std::filesystem::create_directory(artifact_dir / (job.id + ".json"));
      return JobOutput(TrainResultOf(job, 1), std::string(bytes, 'a'));
    };
    return kind;
  }
};

// Issue 15 item 7: the result of a job that cannot be stored fails the job for good; it used to
// stay RUNNING in the store (shown FAILED to nobody) and ran again after a restart.
TEST_F(JobManagerTest, AJobWhoseArtifactCannotBeStoredFailsAndDoesNotRunAgain) {
  ArtifactMaker maker;
  maker.block_artifact = true;
  maker.artifact_dir = dir_ / "artifacts";
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) { kinds->Add(maker.Kind()); }, OneWorker());
  const std::string id = Submit(TrainSpec(1)).id;
  const JobRecord done = AwaitDone(manager(), id);
  EXPECT_EQ(done.state, v1::FAILED);
  EXPECT_THAT(done.error, HasSubstr("cannot store its result"));
  EXPECT_EQ(done.result.kind_case(), v1::JobResult::KIND_NOT_SET);
  const JobRecord stored = *store_->Get(id, /*full=*/true);
  EXPECT_EQ(stored.state, v1::FAILED);
  EXPECT_THAT(stored.error, HasSubstr("cannot store its result"));
  EXPECT_NE(stored.error_code, 0);
  // No digest is left behind for bytes that were never written.
  EXPECT_FALSE(std::filesystem::exists(maker.artifact_dir / (id + ".sha256")));

  Restart();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // five poll intervals
  EXPECT_EQ(manager().Get(id)->state, v1::FAILED);
  EXPECT_EQ(maker.runs.load(), 1);
}

TEST_F(JobManagerTest, AnArtifactBeyondMaxArtifactBytesFailsTheJobAndIsNotStored) {
  ArtifactMaker maker;
  // Above the train spec's bound (about 66 KB, so admission lets it in), below what it makes.
  maker.bytes = 70001;
  JobManagerOptions options = OneWorker();
  options.admission.max_artifact_bytes = 70000;
  const auto manager_scope = StartManager(
      [&](JobKindRegistry* kinds, JobManager*) {
        kinds->Add(maker.Kind());
        JobKind upload;
        upload.id = JobKindId::kUpload;
        kinds->Add(upload);
      },
      options);
  const std::string id = Submit(TrainSpec(1)).id;
  const JobRecord done = AwaitDone(manager(), id);
  EXPECT_EQ(done.state, v1::FAILED);
  EXPECT_EQ(done.error_code, static_cast<int>(absl::StatusCode::kResourceExhausted));
  EXPECT_THAT(done.error, HasSubstr("70001 bytes exceed this server's limit of 70000"));
  EXPECT_THAT(done.error, HasSubstr("--max-artifact-bytes"));
  EXPECT_EQ(artifacts_->ReadBytes(id).status().code(), absl::StatusCode::kNotFound);

  // An upload's artifact is held to the same limit, and nothing is stored for it.
  v1::JobSpec spec;
  spec.mutable_upload()->set_env_id("CartPole-v1");
  const size_t jobs_before = Count();
  const absl::StatusOr<JobRecord> refused =
      manager().AddFinished(spec, [](const std::string& new_id) -> absl::StatusOr<JobOutput> {
        v1::JobResult result;
        result.mutable_upload()->set_dataset(new_id);
        return JobOutput(result, std::string(70001, 'a'));
      });
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(refused.status().message(), HasSubstr("--max-artifact-bytes"));
  EXPECT_EQ(Count(), jobs_before);
  // At the limit it is stored.
  maker.bytes = 70000;
  EXPECT_EQ(AwaitDone(manager(), Submit(TrainSpec(2)).id).state, v1::SUCCEEDED);
}

TEST_F(JobManagerTest, BadOptionsAreRefusedAtStart) {
  JobKindRegistry kinds;
  for (auto change : std::vector<std::function<void(JobManagerOptions&)>>{
           [](JobManagerOptions& o) { o.workers = 65; },
           [](JobManagerOptions& o) { o.workers = -1; },
           [](JobManagerOptions& o) { o.coordinators = 0; },
           [](JobManagerOptions& o) { o.max_queued = 0; }}) {
    JobManagerOptions options;
    change(options);
    EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
    JobManager m(store_.get(), &kinds, options);
    EXPECT_EQ(m.Start().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(JobManagerOptions().Validate().ok());
}

}  // namespace
}  // namespace xrl::server
