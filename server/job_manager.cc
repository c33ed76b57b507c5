#include "server/job_manager.h"

#include <random>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"

namespace xrl::server {
namespace {

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string NewJobId() {
  static thread_local std::mt19937_64 gen{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  uint64_t bits = gen();
  std::string id = "j";
  for (int i = 0; i < 16; ++i, bits >>= 4) id += kHex[bits & 15];
  return id;
}

}  // namespace

absl::Status JobManagerOptions::Validate() const {
  if (workers < 0 || workers > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("workers = ", workers, " is out of range: allowed 0..64 (0 = one per core)"));
  }
  if (coordinators < 1 || coordinators > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("coordinators = ", coordinators, " is out of range: allowed 1..64"));
  }
  if (max_queued < 1 || max_queued > 1000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_queued = ", max_queued, " is out of range: allowed 1..1000000"));
  }
  return absl::OkStatus();
}

JobManager::JobManager(JobStore* store, std::map<std::string, JobRunner> runners,
                       JobManagerOptions options)
    : store_(store), runners_(std::move(runners)), options_(options) {}

JobManager::~JobManager() { Shutdown(); }

void JobManager::AddRunner(const std::string& kind, JobRunner runner) {
  std::lock_guard<std::mutex> lock(mu_);
  runners_[kind] = std::move(runner);
}

absl::Status JobManager::Start() {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  absl::StatusOr<std::vector<JobRecord>> stored = store_->List();
  if (!stored.ok()) return stored.status();
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (JobRecord& job : *stored) {
      next_sequence_ = std::max(next_sequence_, job.sequence + 1);
      if (!job.done()) {
        // Interrupted by a stop or a crash: run again from the start.
        job.state = JobState::kQueued;
        job.progress = 0.0;
        job.metrics = nlohmann::json::object();
        job.start_time_ms = 0;
        queue_[PoolOf(job.kind)].push_back(job.id);
        if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) return s;
        spdlog::info("job {} ({}) re-queued after restart", job.id, job.kind);
      }
      jobs_[job.id] = std::move(job);
    }
    stopping_ = false;
  }
  const int workers = options_.workers > 0
                          ? options_.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { WorkerLoop(0); });
  for (int i = 0; i < options_.coordinators; ++i) workers_.emplace_back([this] { WorkerLoop(1); });
  return absl::OkStatus();
}

void JobManager::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    for (auto& [id, token] : running_) token->Cancel();
  }
  for (std::condition_variable& cv : work_cv_) cv.notify_all();
  change_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

absl::Status JobManager::CommitLocked(JobRecord& job, bool force) {
  ++job.version;
  ++changes_;
  change_cv_.notify_all();
  const auto now = std::chrono::steady_clock::now();
  auto it = last_persist_.find(job.id);
  if (!force && it != last_persist_.end() && now - it->second < options_.persist_interval) {
    return absl::OkStatus();
  }
  last_persist_[job.id] = now;
  return store_->Put(job);
}

absl::StatusOr<JobRecord*> JobManager::FindLocked(const std::string& id) {
  if (absl::Status s = ValidateJobId(id); !s.ok()) return s;
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
  return &it->second;
}

absl::StatusOr<JobRecord> JobManager::Submit(const std::string& kind, const nlohmann::json& spec,
                                             const std::string& parent) {
  if (!runners_.contains(kind)) {
    std::string kinds;
    for (const auto& [k, runner] : runners_) absl::StrAppend(&kinds, kinds.empty() ? "" : ", ", k);
    return absl::InvalidArgumentError(
        absl::StrCat("kind: unknown job kind '", kind, "'; known kinds: ", kinds));
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (static_cast<int>(queue_[0].size() + queue_[1].size()) >= options_.max_queued) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "too many queued jobs (limit ", options_.max_queued, "); wait or cancel some"));
  }
  JobRecord job;
  do {
    job.id = NewJobId();
  } while (jobs_.contains(job.id));
  job.kind = kind;
  job.parent = parent;
  job.spec = spec;
  job.sequence = next_sequence_++;
  job.create_time_ms = NowMs();
  if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) return s;
  jobs_[job.id] = job;
  const int pool = PoolOf(kind);
  queue_[pool].push_back(job.id);
  work_cv_[pool].notify_one();
  return job;
}

absl::StatusOr<JobRecord> JobManager::AddFinished(
    const std::string& kind, const nlohmann::json& spec,
    const std::function<absl::StatusOr<nlohmann::json>(const std::string& id)>& make_artifact) {
  std::string id;
  {
    std::lock_guard<std::mutex> lock(mu_);
    do {
      id = NewJobId();
    } while (jobs_.contains(id));
  }
  absl::StatusOr<nlohmann::json> result = make_artifact(id);  // outside the lock: may be slow
  if (!result.ok()) return result.status();
  std::lock_guard<std::mutex> lock(mu_);
  JobRecord job;
  job.id = id;
  job.kind = kind;
  job.spec = spec;
  job.state = JobState::kSucceeded;
  job.progress = 1.0;
  job.result = *std::move(result);
  job.sequence = next_sequence_++;
  job.create_time_ms = job.start_time_ms = job.end_time_ms = NowMs();
  if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) return s;
  jobs_[id] = job;
  return job;
}

absl::StatusOr<JobRecord> JobManager::Get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  absl::StatusOr<JobRecord*> job = const_cast<JobManager*>(this)->FindLocked(id);
  if (!job.ok()) return job.status();
  return **job;
}

std::vector<JobRecord> JobManager::List() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<JobRecord> out;
  for (const auto& [id, job] : jobs_) out.push_back(job);
  std::sort(out.begin(), out.end(),
            [](const JobRecord& a, const JobRecord& b) { return a.sequence < b.sequence; });
  return out;
}

absl::StatusOr<JobRecord> JobManager::Cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_) {
    // Jobs interrupted by a shutdown run again at the next start; nothing to cancel now.
    return absl::UnavailableError("xrld is shutting down");
  }
  absl::StatusOr<JobRecord*> found = FindLocked(id);
  if (!found.ok()) return found.status();
  JobRecord& job = **found;
  if (job.state == JobState::kQueued) {
    std::erase(queue_[PoolOf(job.kind)], id);
    job.state = JobState::kCancelled;
    job.error = "cancelled before it started";
    job.error_code = static_cast<int>(absl::StatusCode::kCancelled);
    job.end_time_ms = NowMs();
    if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) return s;
  } else if (job.state == JobState::kRunning) {
    if (auto it = running_.find(id); it != running_.end()) it->second->Cancel();
  }
  return job;
}

absl::Status JobManager::Delete(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  absl::StatusOr<JobRecord*> found = FindLocked(id);
  if (!found.ok()) return found.status();
  if (!(*found)->done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("job '", id, "' is ", JobStateName((*found)->state), "; cancel it first"));
  }
  if (absl::Status s = store_->Delete(id); !s.ok()) return s;
  jobs_.erase(id);
  last_persist_.erase(id);
  change_cv_.notify_all();
  return absl::OkStatus();
}

absl::StatusOr<JobRecord> JobManager::WaitForChange(const std::string& id, int64_t after_version,
                                                    std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  auto* self = const_cast<JobManager*>(this);
  absl::StatusOr<JobRecord*> found = self->FindLocked(id);
  if (!found.ok()) return found.status();
  change_cv_.wait_for(lock, timeout, [&] {
    auto it = jobs_.find(id);
    return stopping_ || it == jobs_.end() || it->second.version > after_version ||
           it->second.done();
  });
  found = self->FindLocked(id);
  if (!found.ok()) return found.status();
  return **found;
}

int64_t JobManager::ChangeCount() const {
  std::lock_guard<std::mutex> lock(mu_);
  return changes_;
}

int64_t JobManager::WaitForAnyChange(int64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  change_cv_.wait_for(lock, timeout, [&] { return stopping_ || changes_ > after; });
  return changes_;
}

void JobManager::WorkerLoop(int pool) {
  while (true) {
    std::string id;
    auto token = std::make_shared<util::CancelToken>();
    JobRecord snapshot;
    {
      std::unique_lock<std::mutex> lock(mu_);
      work_cv_[pool].wait(lock, [&] { return stopping_ || !queue_[pool].empty(); });
      if (stopping_) return;
      id = queue_[pool].front();
      queue_[pool].pop_front();
      JobRecord& job = jobs_.at(id);
      job.state = JobState::kRunning;
      job.start_time_ms = NowMs();
      running_[id] = token;
      if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) {
        spdlog::error("job {}: cannot persist: {}", id, s.ToString());
      }
      snapshot = job;
    }
    JobContext context{*token, [this, &id](double progress, const nlohmann::json& metrics) {
                         std::lock_guard<std::mutex> lock(mu_);
                         auto it = jobs_.find(id);
                         if (it == jobs_.end()) return;
                         it->second.progress = std::clamp(progress, 0.0, 1.0);
                         it->second.metrics = metrics;
                         (void)CommitLocked(it->second, /*force=*/false);
                       }};
    spdlog::info("job {} ({}) started", id, snapshot.kind);
    absl::StatusOr<nlohmann::json> result;
    try {
      result = runners_.at(snapshot.kind)(snapshot, context);
    } catch (const std::exception& e) {
      result = absl::InternalError(absl::StrCat("job crashed: ", e.what()));
    }
    std::lock_guard<std::mutex> lock(mu_);
    running_.erase(id);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) continue;
    JobRecord& job = it->second;
    if (stopping_ && token->cancelled() && !result.ok()) {
      // Interrupted by shutdown: left RUNNING in the store, so the next start runs it again.
      spdlog::info("job {} interrupted by shutdown", id);
      continue;
    }
    job.end_time_ms = NowMs();
    if (result.ok()) {
      job.state = JobState::kSucceeded;
      job.progress = 1.0;
      job.result = *std::move(result);
    } else if (result.status().code() == absl::StatusCode::kCancelled && token->cancelled()) {
      job.state = JobState::kCancelled;
      job.error = "cancelled while running";
      job.error_code = static_cast<int>(absl::StatusCode::kCancelled);
    } else {
      job.state = JobState::kFailed;
      job.error = std::string(result.status().message());
      job.error_code = static_cast<int>(result.status().code());
    }
    spdlog::info("job {} {}", id, JobStateName(job.state));
    if (absl::Status s = CommitLocked(job, /*force=*/true); !s.ok()) {
      spdlog::error("job {}: cannot persist: {}", id, s.ToString());
    }
  }
}

}  // namespace xrl::server
