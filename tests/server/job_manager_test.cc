#include "server/job_manager.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/server/in_memory_job_store.h"

namespace xrl::server {
namespace {

using std::chrono::milliseconds;

// Waits until the job is done (or 10 s pass).
JobRecord AwaitDone(JobManager& m, const std::string& id) {
  JobRecord job = *m.Get(id);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!job.done() && std::chrono::steady_clock::now() < deadline) {
    job = *m.WaitForChange(id, job.version, milliseconds(200));
  }
  return job;
}

// A runner that records the order jobs ran in and returns their spec's "x" doubled.
struct Recorder {
  std::mutex mu;
  std::vector<int> order;
  JobRunner runner() {
    return [this](const JobRecord& job, JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
      ctx.report(0.5, {{"half", true}});
      std::lock_guard<std::mutex> lock(mu);
      order.push_back(job.spec["x"].get<int>());
      return nlohmann::json{{"doubled", 2 * job.spec["x"].get<int>()}};
    };
  }
};

// Blocks until released or cancelled.
struct Blocker {
  std::atomic<bool> release{false};
  std::atomic<int> started{0};
  JobRunner runner() {
    return [this](const JobRecord&, JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
      ++started;
      while (!release.load()) {
        if (ctx.cancel.cancelled()) return absl::CancelledError("stopped");
        std::this_thread::sleep_for(milliseconds(1));
      }
      return nlohmann::json{{"ok", true}};
    };
  }
};

TEST(JobManagerTest, RunsJobsInSubmissionOrderAndStoresResults) {
  InMemoryJobStore store;
  Recorder recorder;
  JobManager m(&store, {{"echo", recorder.runner()}}, {.workers = 1});
  std::vector<std::string> ids;
  ASSERT_TRUE(m.Start().ok());
  for (int x = 1; x <= 4; ++x) ids.push_back(m.Submit("echo", {{"x", x}})->id);
  for (const std::string& id : ids) {
    const JobRecord job = AwaitDone(m, id);
    EXPECT_EQ(job.state, JobState::kSucceeded);
    EXPECT_EQ(job.progress, 1.0);
    EXPECT_TRUE(job.error.empty());
  }
  EXPECT_EQ(recorder.order, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(m.Get(ids[2])->result["doubled"], 6);
  // Every finished job is durable.
  EXPECT_EQ(store.Get(ids[3])->state, JobState::kSucceeded);
  EXPECT_EQ(m.List().size(), 4u);
  EXPECT_EQ(m.List()[0].id, ids[0]);
}

TEST(JobManagerTest, FailuresBecomeFailedJobsWithTheError) {
  InMemoryJobStore store;
  JobManager m(&store,
               {{"bad",
                 [](const JobRecord&, JobContext&) -> absl::StatusOr<nlohmann::json> {
                   return absl::InvalidArgumentError("teacher: not found");
                 }}},
               {.workers = 1});
  ASSERT_TRUE(m.Start().ok());
  const JobRecord job = AwaitDone(m, m.Submit("bad", {})->id);
  EXPECT_EQ(job.state, JobState::kFailed);
  EXPECT_NE(job.error.find("teacher: not found"), std::string::npos);
  EXPECT_TRUE(job.result.is_null());
}

TEST(JobManagerTest, CancelQueuedAndRunningJobs) {
  InMemoryJobStore store;
  Blocker blocker;
  JobManager m(&store, {{"block", blocker.runner()}}, {.workers = 1});
  ASSERT_TRUE(m.Start().ok());
  const std::string running = m.Submit("block", {})->id;
  const std::string queued = m.Submit("block", {})->id;
  while (blocker.started.load() == 0) std::this_thread::sleep_for(milliseconds(1));
  EXPECT_EQ(m.Cancel(queued)->state, JobState::kCancelled);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(m.Cancel(running).ok());
  const JobRecord job = AwaitDone(m, running);
  EXPECT_EQ(job.state, JobState::kCancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  EXPECT_EQ(blocker.started.load(), 1);  // the cancelled queued job never ran
  // Cancelling a finished job changes nothing.
  EXPECT_EQ(m.Cancel(running)->version, job.version);
}

TEST(JobManagerTest, WatchersSeeProgress) {
  InMemoryJobStore store;
  Blocker blocker;
  JobManager m(&store,
               {{"steps",
                 [&](const JobRecord&, JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
                   for (int i = 1; i <= 3; ++i) {
                     ctx.report(i / 3.0, {{"step", i}});
                     std::this_thread::sleep_for(milliseconds(20));
                   }
                   return nlohmann::json::object();
                 }}},
               {.workers = 1});
  ASSERT_TRUE(m.Start().ok());
  JobRecord job = *m.Submit("steps", {});
  std::vector<double> seen;
  while (!job.done()) {
    job = *m.WaitForChange(job.id, job.version, milliseconds(2000));
    seen.push_back(job.progress);
  }
  EXPECT_GE(seen.size(), 3u);  // at least running, some progress, done
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST(JobManagerTest, UnfinishedJobsRunAgainAfterRestart) {
  InMemoryJobStore store;
  std::string interrupted, waiting;
  {
    Blocker blocker;
    JobManager m(&store, {{"block", blocker.runner()}}, {.workers = 1});
    ASSERT_TRUE(m.Start().ok());
    interrupted = m.Submit("block", {})->id;
    waiting = m.Submit("block", {})->id;
    while (blocker.started.load() == 0) std::this_thread::sleep_for(milliseconds(1));
    m.Shutdown();
    EXPECT_EQ(store.Get(interrupted)->state, JobState::kRunning);
    EXPECT_EQ(store.Get(waiting)->state, JobState::kQueued);
  }
  JobManager again(&store,
                   {{"block",
                     [](const JobRecord&, JobContext&) -> absl::StatusOr<nlohmann::json> {
                       return nlohmann::json{{"rerun", true}};
                     }}},
                   {.workers = 1});
  ASSERT_TRUE(again.Start().ok());
  EXPECT_EQ(AwaitDone(again, interrupted).result["rerun"], true);
  EXPECT_EQ(AwaitDone(again, waiting).state, JobState::kSucceeded);
  // New jobs continue the submission sequence.
  EXPECT_GT(again.Submit("block", {})->sequence, store.Get(waiting)->sequence);
}

TEST(JobManagerTest, BadRequests) {
  InMemoryJobStore store;
  Blocker blocker;
  JobManager m(&store, {{"block", blocker.runner()}}, {.workers = 1, .max_queued = 2});
  ASSERT_TRUE(m.Start().ok());
  const auto unknown = m.Submit("train", {});
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("known kinds: block"), std::string::npos);
  const std::string first = m.Submit("block", {})->id;
  while (blocker.started.load() == 0) std::this_thread::sleep_for(milliseconds(1));
  ASSERT_TRUE(m.Submit("block", {}).ok());
  ASSERT_TRUE(m.Submit("block", {}).ok());
  EXPECT_EQ(m.Submit("block", {}).status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(m.Get("../../etc").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(m.Get("j0123456789abcdef").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(m.Delete(first).code(), absl::StatusCode::kFailedPrecondition);
  blocker.release = true;
  AwaitDone(m, first);
  EXPECT_TRUE(m.Delete(first).ok());
  EXPECT_EQ(m.Get(first).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store.Get(first).status().code(), absl::StatusCode::kNotFound);
  JobManagerOptions bad;
  bad.workers = 100;
  EXPECT_NE(bad.Validate().message().find("workers"), std::string::npos);
}

}  // namespace
}  // namespace xrl::server

namespace xrl::server {
namespace {

TEST(JobManagerTest, CoordinatorJobsRunBesideTheWorkersAndTagTheirChildren) {
  InMemoryJobStore store;
  Recorder recorder;
  // One worker: a coordinator that took it would wait for its child forever.
  JobManager m(&store, {{"echo", recorder.runner()}}, {.workers = 1});
  m.AddRunner("pipeline",
              [&m](const JobRecord& job, JobContext&) -> absl::StatusOr<nlohmann::json> {
                absl::StatusOr<JobRecord> child = m.Submit("echo", {{"x", 21}}, job.id);
                if (!child.ok()) return child.status();
                int64_t seen = m.ChangeCount();
                while (!m.Get(child->id)->done())
                  seen = m.WaitForAnyChange(seen, milliseconds(100));
                return m.Get(child->id)->result;
              });
  ASSERT_TRUE(m.Start().ok());
  const std::string id = m.Submit("pipeline", nlohmann::json::object())->id;
  const JobRecord done = AwaitDone(m, id);
  ASSERT_EQ(done.state, JobState::kSucceeded) << done.error;
  EXPECT_EQ(done.result["doubled"], 42);
  const std::vector<JobRecord> all = m.List();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].parent, id);
  EXPECT_EQ(store.Get(all[1].id)->parent, id);  // persisted
  EXPECT_TRUE(all[0].parent.empty());
}

}  // namespace
}  // namespace xrl::server
