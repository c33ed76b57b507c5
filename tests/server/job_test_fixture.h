// The one fixture of the job-layer tests: a fresh temp directory holding a real SqliteJobStore
// (jobs.db) and an ArtifactStore (artifacts/), a JobKindRegistry and a JobManager over them, and
// helpers to wait for jobs and to build specs.
#ifndef XRL_TESTS_SERVER_JOB_TEST_FIXTURE_H_
#define XRL_TESTS_SERVER_JOB_TEST_FIXTURE_H_

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "server/artifact_store.h"
#include "server/job_kind.h"
#include "server/job_manager.h"
#include "server/sqlite_job_store.h"
#include "tests/server/record_matchers.h"
#include "tests/testdata_path.h"

namespace xrl::server::testing {

// Waits until job `id` is done (or `timeout` passes: the test then fails) and returns it as the
// manager shows it (full view).
inline JobRecord AwaitDone(const JobManager& manager, const std::string& id,
                           std::chrono::seconds timeout = std::chrono::seconds(60)) {
  absl::StatusOr<JobRecord> job = manager.Get(id);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (job.ok() && !job->done() && std::chrono::steady_clock::now() < deadline) {
    job = manager.WaitForChange(id, job->version, std::chrono::milliseconds(200));
  }
  if (!job.ok()) {
    ADD_FAILURE() << "job " << id << ": " << job.status();
    return {};
  }
  EXPECT_TRUE(job->done()) << "job " << id << " is still " << JobStateName(job->state);
  return *std::move(job);
}

// Waits until `condition` holds (polled every millisecond; the test fails after `timeout`).
inline bool AwaitTrue(const std::function<bool()>& condition,
                      std::chrono::seconds timeout = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "condition not met within " << timeout.count() << " s";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// A counter fake runs wait on, until it reaches a value (or their job is cancelled). Open()
// raises it to 1, Wait() waits for 1.
class Gate {
 public:
  void Open() { Raise(1); }
  void Raise(int to) {
    std::lock_guard<std::mutex> lock(mu_);
    value_ = std::max(value_, to);
    cv_.notify_all();
  }
  bool Wait(const util::CancelToken& cancel) { return WaitFor(1, cancel); }
  // True once the counter is at least `at_least`; false as soon as `cancel` is set.
  bool WaitFor(int at_least, const util::CancelToken& cancel) {
    std::unique_lock<std::mutex> lock(mu_);
    while (value_ < at_least) {
      if (cancel.cancelled()) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int value_ = 0;
};

// A train spec (real kinds: CartPole-v1 with `timesteps` steps; fake kinds: `seed` tags it).
inline v1::JobSpec TrainSpec(uint64_t seed, int64_t timesteps = 0,
                             const std::string& env_id = "CartPole-v1") {
  v1::JobSpec spec;
  spec.mutable_train()->set_env_id(env_id);
  spec.mutable_train()->set_seed(seed);
  if (timesteps > 0) spec.mutable_train()->set_timesteps(timesteps);
  return spec;
}

// A kind under `name` whose validation passes the spec through (no references) and whose run is
// `run`.
inline JobKind FakeKind(
    const std::string& name,
    std::function<absl::StatusOr<v1::JobResult>(const JobRecord&, JobContext&)> run,
    bool coordinator = false) {
  JobKind kind;
  kind.id = *FindJobKind(name);
  kind.coordinator = coordinator;
  kind.validate = [](const v1::JobSpec& spec, const JobLookup&) -> absl::StatusOr<ValidatedSpec> {
    return ValidatedSpec{spec, {}};
  };
  kind.run = std::move(run);
  return kind;
}

// Options for tests: two workers, and idle workers look at the queue every 20 ms.
inline JobManagerOptions TestManagerOptions() {
  JobManagerOptions options;
  options.workers = 2;
  options.coordinators = 2;
  options.poll_interval = std::chrono::milliseconds(20);
  options.persist_interval = std::chrono::milliseconds(0);
  return options;
}

class JobTest : public ::testing::Test {
 protected:
  // Fills a fresh registry for a manager being made (the manager is not started yet).
  using KindsFn = std::function<void(JobKindRegistry* kinds, JobManager* manager)>;

  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_server_test_");
    ASSERT_FALSE(dir_.empty());
    std::filesystem::create_directory(dir_ / "artifacts");
    artifacts_ = std::make_unique<LocalArtifactStore>((dir_ / "artifacts").string());
    OpenStore();
  }

  void TearDown() override {
    StopManager();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  std::string DbPath() const { return (dir_ / "jobs.db").string(); }

  void OpenStore() {
    absl::StatusOr<std::unique_ptr<SqliteJobStore>> store =
        SqliteJobStore::Open(DbPath(), artifacts_.get());
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = *std::move(store);
  }

  // Stops the fixture's manager when it goes out of scope, so that no run outlives the test's
  // locals its kinds use (declare those before the scope). After KeepUntilTearDown() the manager
  // runs until TearDown (for kinds that use only the fixture's members).
  class [[nodiscard]] ManagerScope {
   public:
    explicit ManagerScope(JobTest* test) : test_(test) {}
    ManagerScope(ManagerScope&& other) noexcept : test_(std::exchange(other.test_, nullptr)) {}
    ManagerScope& operator=(ManagerScope&&) = delete;
    ~ManagerScope() {
      if (test_ != nullptr) test_->StopManager();
    }
    void KeepUntilTearDown() { test_ = nullptr; }

   private:
    JobTest* test_;
  };

  // A new registry filled by `fill` and a started manager over the store, or over `store` when
  // given (a fake in front of it; it must outlive the manager), replacing any earlier manager,
  // which is shut down first.
  ManagerScope StartManager(KindsFn fill, JobManagerOptions options = TestManagerOptions(),
                            JobStore* store = nullptr) {
    StopManager();
    fill_ = std::move(fill);
    options_ = options;
    kinds_ = std::make_unique<JobKindRegistry>();
    manager_ = std::make_unique<JobManager>(store != nullptr ? store : store_.get(), kinds_.get(),
                                            options);
    fill_(kinds_.get(), manager_.get());
    const absl::Status started = manager_->Start();
    EXPECT_TRUE(started.ok()) << started;
    return ManagerScope(this);
  }

  // Shuts the manager down and destroys it (jobs it was running stay RUNNING in the store).
  void StopManager() {
    manager_.reset();
    kinds_.reset();
  }

  // A server restart: the manager goes, the database is closed and opened again, and a new
  // manager with the same kinds (or `fill`, when given) starts on it (with the first one's scope).
  void Restart(KindsFn fill = nullptr) {
    StopManager();
    store_.reset();
    OpenStore();
    StartManager(fill ? std::move(fill) : fill_, options_).KeepUntilTearDown();
  }

  JobManager& manager() { return *manager_; }

  // Submits `spec` to the manager and waits until it is done; the test fails unless it SUCCEEDED.
  JobRecord Run(const v1::JobSpec& spec) {
    absl::StatusOr<JobRecord> job = manager().Submit(spec);
    EXPECT_TRUE(job.ok()) << job.status() << "\n" << spec.DebugString();
    if (!job.ok()) return {};
    const JobRecord done = AwaitDone(manager(), job->id);
    EXPECT_EQ(done.state, v1::SUCCEEDED) << done.error << "\n" << spec.DebugString();
    return done;
  }

  std::filesystem::path dir_;
  std::unique_ptr<LocalArtifactStore> artifacts_;
  std::unique_ptr<SqliteJobStore> store_;
  // Invariant: kinds_ outlives manager_ (the manager reads it until it is destroyed).
  std::unique_ptr<JobKindRegistry> kinds_;
  std::unique_ptr<JobManager> manager_;
  KindsFn fill_;
  JobManagerOptions options_;
};

}  // namespace xrl::server::testing

#endif  // XRL_TESTS_SERVER_JOB_TEST_FIXTURE_H_
