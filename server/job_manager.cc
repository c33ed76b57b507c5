#include "server/job_manager.h"

#include <unistd.h>

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"

namespace xrl::server {
namespace {

void StripToBasic(JobRecord& job) {
  job.metrics.Clear();
  job.result.Clear();
}

std::string OwnerName() {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  return absl::StrCat(host, ":", getpid(), ":", NewJobId().substr(1, 8));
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

JobManager::JobManager(JobStore* store, const JobKindRegistry* kinds, JobManagerOptions options)
    : store_(store), kinds_(kinds), options_(options), owner_(OwnerName()) {}

JobManager::~JobManager() { Shutdown(); }

absl::Status JobManager::Start() {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  // This server owns its store: whatever was running was interrupted by a stop or a crash.
  absl::StatusOr<int> requeued = store_->RequeueRunning();
  if (!requeued.ok()) return requeued.status();
  if (*requeued > 0) spdlog::info("{} interrupted job(s) re-queued", *requeued);
  pool_kinds_[0] = kinds_->Names(/*coordinator=*/false);
  pool_kinds_[1] = kinds_->Names(/*coordinator=*/true);
  {
    std::lock_guard<std::mutex> lock(mu_);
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
    for (auto& [id, live] : live_) live.token->Cancel();
  }
  for (std::condition_variable& cv : work_cv_) cv.notify_all();
  change_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void JobManager::NotifyLocked(int pool) {
  ++changes_;
  change_cv_.notify_all();
  if (pool >= 0) {
    ++submissions_[pool];
    work_cv_[pool].notify_one();
  }
}

absl::StatusOr<ValidatedSpec> JobManager::Validate(const v1::JobSpec& spec) const {
  const std::string name = KindName(spec);
  const JobKind* kind = kinds_->Find(name);
  if (name.empty() || kind == nullptr || !kind->validate) {
    return absl::InvalidArgumentError(
        name.empty() ? "spec: one of train, collect, distill, evaluate or pipeline is required"
                     : absl::StrCat("spec: ", name, " jobs cannot be submitted"));
  }
  return kind->validate(spec, [this](const std::string& id) { return Get(id, /*full=*/false); });
}

absl::StatusOr<JobRecord> JobManager::Submit(const v1::JobSpec& spec, const std::string& parent) {
  absl::StatusOr<ValidatedSpec> validated = Validate(spec);
  if (!validated.ok()) return validated.status();
  return SubmitValidated(*validated, parent);
}

absl::StatusOr<JobRecord> JobManager::SubmitValidated(const ValidatedSpec& spec,
                                                      const std::string& parent) {
  JobRecord job;
  job.kind = KindName(spec.spec);
  const JobKind* kind = kinds_->Find(job.kind);
  if (kind == nullptr) return absl::InvalidArgumentError("spec: unknown job kind");
  job.parent = parent;
  job.spec = spec.spec;
  job.state = v1::QUEUED;
  job.create_time_ms = NowMs();
  job.version = 1;
  absl::StatusOr<JobRecord> stored;
  for (int attempt = 0; attempt < 4; ++attempt) {
    job.id = NewJobId();
    stored = store_->Insert(job, spec.refs, options_.max_queued);
    if (stored.status().code() != absl::StatusCode::kAlreadyExists) break;
  }
  if (!stored.ok()) return stored.status();
  std::lock_guard<std::mutex> lock(mu_);
  NotifyLocked(kind->coordinator ? 1 : 0);
  return stored;
}

absl::StatusOr<JobRecord> JobManager::AddFinished(
    const v1::JobSpec& spec,
    const std::function<absl::StatusOr<v1::JobResult>(const std::string& id)>& make_artifact) {
  JobRecord job;
  // A fresh id: an artifact is written under it before the record exists.
  do {
    job.id = NewJobId();
  } while (store_->Get(job.id, /*full=*/false).ok());
  absl::StatusOr<v1::JobResult> result = make_artifact(job.id);
  if (!result.ok()) return result.status();
  job.kind = KindName(spec);
  job.spec = spec;
  job.state = v1::SUCCEEDED;
  job.progress = 1.0;
  job.result = *std::move(result);
  job.create_time_ms = job.start_time_ms = job.end_time_ms = NowMs();
  job.version = 1;
  absl::StatusOr<JobRecord> stored = store_->Insert(job, {}, 0);
  if (!stored.ok()) return stored.status();
  std::lock_guard<std::mutex> lock(mu_);
  NotifyLocked(-1);
  return stored;
}

absl::StatusOr<JobRecord> JobManager::Get(const std::string& id, bool full) const {
  if (absl::Status s = ValidateJobId(id); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto it = live_.find(id); it != live_.end() && !it->second.finishing) {
      JobRecord job = it->second.job;
      if (!full) StripToBasic(job);
      return job;
    }
  }
  return store_->Get(id, full);
}

absl::StatusOr<JobPage> JobManager::List(const JobFilter& filter) const {
  absl::StatusOr<JobPage> page = store_->List(filter);
  if (!page.ok()) return page.status();
  std::lock_guard<std::mutex> lock(mu_);
  for (JobRecord& job : page->jobs) {
    auto it = live_.find(job.id);
    if (it == live_.end() || it->second.finishing || it->second.job.version <= job.version) {
      continue;
    }
    job = it->second.job;
    if (!filter.full) StripToBasic(job);
  }
  return page;
}

absl::StatusOr<JobRecord> JobManager::Cancel(const std::string& id) {
  if (absl::Status s = ValidateJobId(id); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_) {
    // Jobs interrupted by a shutdown run again at the next start; nothing to cancel now.
    return absl::UnavailableError("xrld is shutting down");
  }
  if (auto it = live_.find(id); it != live_.end() && !it->second.finishing) {
    it->second.cancel_requested = true;
    it->second.token->Cancel();
    return it->second.job;
  }
  // Invariant: workers claim under mu_, so a job not in live_ is not between claim and run.
  absl::StatusOr<JobRecord> job = store_->CancelIfQueued(id);
  if (job.ok() && job->state == v1::CANCELLED) NotifyLocked(-1);
  return job;
}

absl::Status JobManager::Delete(const std::string& id,
                                const std::function<absl::Status()>& remove_artifact) {
  if (absl::Status s = ValidateJobId(id); !s.ok()) return s;
  if (absl::Status s = store_->Delete(id, remove_artifact); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  NotifyLocked(-1);
  return absl::OkStatus();
}

absl::StatusOr<JobRecord> JobManager::WaitForChange(const std::string& id, int64_t after_version,
                                                    std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int64_t seen;
    {
      std::lock_guard<std::mutex> lock(mu_);
      seen = changes_;
    }
    absl::StatusOr<JobRecord> job = Get(id, /*full=*/true);
    if (!job.ok() || job->version > after_version || job->done()) return job;
    std::unique_lock<std::mutex> lock(mu_);
    const bool changed =
        change_cv_.wait_until(lock, deadline, [&] { return stopping_ || changes_ != seen; });
    if (!changed || stopping_) {
      lock.unlock();
      return Get(id, /*full=*/true);
    }
    // Any job's change wakes every watcher; one whose job is not running here reads the store at
    // most every 20 ms, so a busy training run does not turn watchers into a stream of reads.
    if (!live_.contains(id)) {
      change_cv_.wait_until(
          lock,
          std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(20)),
          [&] { return stopping_ || live_.contains(id); });
    }
  }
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

void JobManager::Report(const std::string& id, double progress, const v1::JobMetrics& metrics) {
  JobRecord to_save;
  int64_t epoch = 0;
  std::shared_ptr<util::CancelToken> token;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = live_.find(id);
    if (it == live_.end()) return;
    Live& live = it->second;
    live.job.progress = std::clamp(progress, 0.0, 1.0);
    live.job.metrics = metrics;
    ++live.job.version;
    NotifyLocked(-1);
    const auto now = std::chrono::steady_clock::now();
    if (now - live.last_persist < options_.persist_interval) return;
    live.last_persist = now;
    to_save = live.job;
    epoch = live.job.lease_epoch;
    token = live.token;
  }
  if (absl::Status s = store_->SaveProgress(to_save, epoch); !s.ok()) {
    spdlog::warn("job {}: {}", id, s.ToString());
    // A run that lost its claim stops: another run of the job has replaced it.
    if (s.code() == absl::StatusCode::kAborted) token->Cancel();
  }
}

void JobManager::WorkerLoop(int pool) {
  while (true) {
    auto token = std::make_shared<util::CancelToken>();
    std::optional<JobRecord> claimed;
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (stopping_) return;
      const int64_t seen = submissions_[pool];
      // Claimed under mu_ so that Cancel never misses a job between its claim and its run.
      absl::StatusOr<std::optional<JobRecord>> next = store_->ClaimNext(pool_kinds_[pool], owner_);
      if (!next.ok()) spdlog::error("claiming a job: {}", next.status().ToString());
      if (next.ok() && next->has_value()) {
        claimed = std::move(**next);
        live_[claimed->id] = {*claimed, token, std::chrono::steady_clock::now()};
        NotifyLocked(-1);
      } else {
        work_cv_[pool].wait_for(lock, options_.poll_interval,
                                [&] { return stopping_ || submissions_[pool] != seen; });
        continue;
      }
    }
    RunClaimed(token, *std::move(claimed));
  }
}

void JobManager::RunClaimed(std::shared_ptr<util::CancelToken> token, JobRecord job) {
  const std::string id = job.id;
  const int64_t epoch = job.lease_epoch;
  JobContext context{*token, [this, &id](double progress, const v1::JobMetrics& metrics) {
                       Report(id, progress, metrics);
                     }};
  spdlog::info("job {} ({}) started", id, job.kind);
  const JobKind* kind = kinds_->Find(job.kind);
  absl::StatusOr<v1::JobResult> result =
      absl::InternalError(absl::StrCat("no runner for job kind '", job.kind, "'"));
  if (kind != nullptr && kind->run) {
    try {
      result = kind->run(job, context);
    } catch (const std::exception& e) {
      result = absl::InternalError(absl::StrCat("job crashed: ", e.what()));
    }
  }
  JobRecord final;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && token->cancelled() && !result.ok() && !live_.at(id).cancel_requested) {
      // Interrupted by shutdown: left RUNNING in the store, so the next start runs it again.
      live_.erase(id);
      spdlog::info("job {} interrupted by shutdown", id);
      return;
    }
    final = live_.at(id).job;
  }
  final.end_time_ms = NowMs();
  ++final.version;
  if (result.ok()) {
    final.state = v1::SUCCEEDED;
    final.progress = 1.0;
    final.result = *std::move(result);
  } else if (result.status().code() == absl::StatusCode::kCancelled && token->cancelled()) {
    final.state = v1::CANCELLED;
    final.error = "cancelled while running";
    final.error_code = static_cast<int>(absl::StatusCode::kCancelled);
  } else {
    final.state = v1::FAILED;
    final.error = std::string(result.status().message());
    final.error_code = static_cast<int>(result.status().code());
  }
  spdlog::info("job {} {}", id, JobStateName(final.state));
  // Invariant: from here until the live record goes, readers read the store, which has the run
  // RUNNING until Finish commits and finished afterwards: no reader sees the end before it is
  // durable, nor RUNNING again after it has seen the end.
  {
    std::lock_guard<std::mutex> lock(mu_);
    live_.at(id).finishing = true;
  }
  if (absl::Status s = store_->Finish(final, epoch); !s.ok()) {
    spdlog::error("job {}: cannot record its end: {}", id, s.ToString());
  }
  std::lock_guard<std::mutex> lock(mu_);
  live_.erase(id);
  NotifyLocked(-1);
}

}  // namespace xrl::server
