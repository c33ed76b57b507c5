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

// The compute pool's size: options.workers, or one per core.
int WorkerThreads(const JobManagerOptions& options) {
  return options.workers > 0 ? options.workers
                             : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int64_t ArtifactBytes(const JobOutput& output) {
  return output.artifact.has_value() ? static_cast<int64_t>(output.artifact->size()) : 0;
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
  if (max_attempts < 1 || max_attempts > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts = ", max_attempts, " is out of range: allowed 1..100"));
  }
  if (checkpoint_interval.count() < 0 || checkpoint_interval.count() > 86400000) {
    return absl::InvalidArgumentError(
        absl::StrCat("checkpoint_interval = ", checkpoint_interval.count(),
                     " ms is out of range: allowed 0..86400000"));
  }
  if (renew_interval.count() < 1 || reap_interval.count() < 1 || poll_interval.count() < 1) {
    return absl::InvalidArgumentError("renew, reap and poll intervals must be >= 1 ms");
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
  if (!store_->shared()) {
    // This server owns its store: whatever was running was interrupted by a stop or a crash.
    absl::StatusOr<int> requeued = store_->RequeueRunning();
    if (!requeued.ok()) return requeued.status();
    if (*requeued > 0) spdlog::info("{} interrupted job(s) re-queued", *requeued);
  }
  pool_kinds_[0] = kinds_->Names(/*coordinator=*/false);
  pool_kinds_[1] = kinds_->Names(/*coordinator=*/true);
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = false;
  }
  store_->SetListener([this](const JobEvent& event) { OnStoreEvent(event); });
  const int workers = WorkerThreads(options_);
  if (options_.run_jobs) {
    for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { WorkerLoop(0); });
    for (int i = 0; i < options_.coordinators; ++i) {
      workers_.emplace_back([this] { WorkerLoop(1); });
    }
  }
  keeper_ = std::thread([this] { KeeperLoop(); });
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
  keeper_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  if (keeper_.joinable()) keeper_.join();
  store_->SetListener(nullptr);
}

void JobManager::OnStoreEvent(const JobEvent& event) {
  std::lock_guard<std::mutex> lock(mu_);
  if (event.kind == JobEvent::Kind::kCancelled) {
    if (auto it = live_.find(event.job_id); it != live_.end() && !it->second.finishing) {
      it->second.cancel_requested = true;
      it->second.token->Cancel();
    }
  }
  ++changes_;
  change_cv_.notify_all();
  if (event.kind == JobEvent::Kind::kQueued) {
    for (int pool = 0; pool < 2; ++pool) {
      ++submissions_[pool];
      work_cv_[pool].notify_one();
    }
  }
}

void JobManager::RenewLiveRuns() {
  std::vector<std::pair<std::string, int64_t>> runs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [id, live] : live_) {
      if (!live.finishing) runs.emplace_back(id, live.job.lease_epoch);
    }
  }
  for (const auto& [id, epoch] : runs) {
    absl::StatusOr<bool> cancel = store_->Renew(id, epoch);
    if (!cancel.ok() && cancel.status().code() != absl::StatusCode::kAborted) {
      // The store is unreachable: the run goes on, and the lease may lapse meanwhile.
      spdlog::warn("job {}: cannot renew its lease: {}", id, cancel.status().ToString());
      continue;
    }
    std::lock_guard<std::mutex> lock(mu_);
    auto it = live_.find(id);
    if (it == live_.end() || it->second.job.lease_epoch != epoch || it->second.finishing) continue;
    if (!cancel.ok()) {
      spdlog::warn("job {}: run {} lost its lease to another run; stopping it", id, epoch);
      it->second.lease_lost = true;
      it->second.token->Cancel();
    } else if (*cancel) {
      it->second.cancel_requested = true;
      it->second.token->Cancel();
    }
  }
}

void JobManager::KeeperLoop() {
  auto next_renew = std::chrono::steady_clock::now() + options_.renew_interval;
  // Only a shared store has other servers' expired leases to reap; a private one never wakes for
  // it.
  auto next_reap = store_->shared() ? std::chrono::steady_clock::now()
                                    : std::chrono::steady_clock::time_point::max();
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      keeper_cv_.wait_until(lock, std::min(next_renew, next_reap), [&] { return stopping_; });
      if (stopping_) return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_renew) {
      RenewLiveRuns();
      next_renew = now + options_.renew_interval;
    }
    if (now >= next_reap) {
      absl::StatusOr<int> reaped = store_->ReapExpired(options_.max_attempts);
      if (!reaped.ok()) {
        spdlog::warn("reaping expired leases: {}", reaped.status().ToString());
      } else if (*reaped > 0) {
        spdlog::info("{} job(s) whose server stopped renewing re-queued or failed", *reaped);
        std::lock_guard<std::mutex> lock(mu_);
        NotifyLocked(0);
        NotifyLocked(1);
      }
      next_reap = now + options_.reap_interval;
    }
  }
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
  const std::optional<JobKindId> kind_id = JobKindOf(spec);
  const JobKind* kind = kind_id.has_value() ? kinds_->Find(*kind_id) : nullptr;
  if (kind == nullptr || !kind->validate) {
    return absl::InvalidArgumentError(
        kind_id.has_value()
            ? absl::StrCat("spec: ", JobKindName(*kind_id), " jobs cannot be submitted")
            : "spec: one of train, collect, distill, evaluate or pipeline is required");
  }
  return kind->validate(spec, [this](const std::string& id) { return Get(id, /*full=*/false); });
}

absl::StatusOr<JobRecord> JobManager::Submit(const v1::JobSpec& spec, const std::string& parent) {
  absl::StatusOr<ValidatedSpec> validated = Validate(spec);
  if (!validated.ok()) return validated.status();
  if (absl::Status s = Admit(validated->spec, options_.admission); !s.ok()) return s;
  return SubmitValidated(*validated, parent);
}

absl::StatusOr<JobRecord> JobManager::SubmitValidated(const ValidatedSpec& spec,
                                                      const std::string& parent) {
  JobRecord job;
  const std::optional<JobKindId> id = JobKindOf(spec.spec);
  const JobKind* kind = id.has_value() ? kinds_->Find(*id) : nullptr;
  if (kind == nullptr) return absl::InvalidArgumentError("spec: unknown job kind");
  job.kind = *id;
  job.parent = parent;
  job.spec = spec.spec;
  job.state = v1::QUEUED;
  job.create_time_ms = NowMs();
  job.version = 1;
  absl::StatusOr<JobRecord> stored;
  for (int attempt = 0; attempt < 4; ++attempt) {
    job.id = NewJobId();
    stored = store_->Insert(job, spec.refs, options_.max_queued, std::nullopt);
    if (stored.status().code() != absl::StatusCode::kAlreadyExists) break;
  }
  if (!stored.ok()) return stored.status();
  std::lock_guard<std::mutex> lock(mu_);
  NotifyLocked(kind->coordinator ? 1 : 0);
  return stored;
}

absl::StatusOr<JobRecord> JobManager::AddFinished(
    const v1::JobSpec& spec,
    const std::function<absl::StatusOr<JobOutput>(const std::string& id)>& make_output) {
  JobRecord job;
  // A fresh id: the output names it before the record exists.
  do {
    job.id = NewJobId();
  } while (store_->Get(job.id, /*full=*/false).ok());
  absl::StatusOr<JobOutput> output = make_output(job.id);
  if (!output.ok()) return output.status();
  if (absl::Status s = AdmitArtifactBytes(ArtifactBytes(*output), options_.admission); !s.ok()) {
    return s;
  }
  const std::optional<JobKindId> kind = JobKindOf(spec);
  if (!kind.has_value()) return absl::InvalidArgumentError("spec: unknown job kind");
  job.kind = *kind;
  job.spec = spec;
  job.state = v1::SUCCEEDED;
  job.progress = 1.0;
  job.result = std::move(output->result);
  job.create_time_ms = job.start_time_ms = job.end_time_ms = NowMs();
  job.version = 1;
  absl::StatusOr<JobRecord> stored = store_->Insert(job, {}, 0, output->artifact);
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
  if (auto it = live_.find(id); it != live_.end() && it->second.finishing) {
    // Asked again: the first request decided the end (CANCELLED, unless the run failed first).
    if (it->second.cancel_requested) return it->second.job;
    // Its end (state, result, artifact) is being committed: the answer is "too late", not an OK
    // that the job's end would then contradict.
    return absl::FailedPreconditionError(
        absl::StrCat("job ", id, " is already storing its end; too late to cancel it"));
  }
  if (auto it = live_.find(id); it != live_.end()) {
    // The request is stored before the run is told, so that it outlives this process: a crash
    // before the run ends leaves the job marked, and the restart (or, with a shared store, the
    // reaper) ends it CANCELLED instead of running it again.
    if (absl::StatusOr<JobRecord> marked = store_->Cancel(id); !marked.ok()) {
      spdlog::warn(
          "job {}: the cancel request could not be stored ({}); the run is stopped, but "
          "a crash before it ends would run the job again",
          id, marked.status().ToString());
    }
    it->second.cancel_requested = true;
    it->second.token->Cancel();
    return it->second.job;
  }
  // Invariant: workers claim under mu_, so a job not in live_ is not between claim and run here
  // (a RUNNING one in a shared store runs on another server, which the store tells).
  absl::StatusOr<JobRecord> job = store_->Cancel(id);
  if (job.ok() && job->state == v1::CANCELLED) NotifyLocked(-1);
  return job;
}

absl::Status JobManager::Delete(const std::string& id) {
  if (absl::Status s = ValidateJobId(id); !s.ok()) return s;
  if (absl::Status s = store_->Delete(id); !s.ok()) return s;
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
    // In a shared store a missed event (the listening connection was down) costs at most one
    // poll interval.
    const auto until =
        store_->shared()
            ? std::min(deadline, std::chrono::steady_clock::now() + options_.poll_interval)
            : deadline;
    const bool changed =
        change_cv_.wait_until(lock, until, [&] { return stopping_ || changes_ != seen; });
    if (stopping_ || (!changed && std::chrono::steady_clock::now() >= deadline)) {
      lock.unlock();
      return Get(id, /*full=*/true);
    }
    if (!changed) continue;
    // Any job's change wakes every watcher; one whose job is not running here reads the store at
    // most every 20 ms, so a busy training run does not turn watchers into a stream of reads.
    // (A job running on another server wakes watchers through store events.)
    if (!live_.contains(id)) {
      change_cv_.wait_until(
          lock,
          std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(20)),
          [&] { return stopping_ || live_.contains(id); });
    }
  }
}

JobManager::PoolUsage JobManager::Usage(bool coordinator) const {
  PoolUsage usage;
  if (!options_.run_jobs) return usage;
  usage.threads = coordinator ? options_.coordinators : WorkerThreads(options_);
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [id, live] : live_) {
    const JobKind* kind = kinds_->Find(live.job.kind);
    if (kind != nullptr && kind->coordinator == coordinator) ++usage.busy;
  }
  return usage;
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
      NoteClaimLocked(next.status());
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

void JobManager::NoteClaimLocked(const absl::Status& status) {
  // While the store is down every worker fails every poll: one line per kClaimLogInterval, with
  // the count of the failures in between, and one when claims work again.
  constexpr auto kClaimLogInterval = std::chrono::seconds(30);
  if (status.ok()) {
    if (claim_failures_ > 0) {
      spdlog::info("claiming jobs works again after {} failed claim(s)", claim_failures_);
    }
    claim_failures_ = 0;
    claim_failures_unlogged_ = 0;
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  ++claim_failures_;
  if (claim_failures_ > 1 && now - last_claim_log_ < kClaimLogInterval) {
    ++claim_failures_unlogged_;
    return;
  }
  if (claim_failures_unlogged_ > 0) {
    spdlog::error("claiming a job: {} ({} more failed claim(s) since the last report)",
                  status.ToString(), claim_failures_unlogged_);
  } else {
    spdlog::error("claiming a job: {}", status.ToString());
  }
  last_claim_log_ = now;
  claim_failures_unlogged_ = 0;
}

void JobManager::AttachCheckpoints(const std::string& id, int64_t epoch, JobContext* context) {
  absl::StatusOr<std::optional<std::string>> saved = store_->LoadCheckpoint(id);
  if (!saved.ok()) {
    spdlog::warn("job {}: its checkpoint cannot be used ({}); it starts from the beginning", id,
                 saved.status().ToString());
  } else if (saved->has_value()) {
    context->resume_from = std::move(**saved);
  }
  auto last =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  const std::chrono::milliseconds interval = options_.checkpoint_interval;
  context->checkpoint_due = [last, interval] {
    return std::chrono::steady_clock::now() - *last >= interval;
  };
  context->save_checkpoint = [this, id, epoch, last](std::string bytes) {
    *last = std::chrono::steady_clock::now();
    absl::Status s = store_->SaveCheckpoint(id, epoch, bytes);
    if (s.code() == absl::StatusCode::kAborted) return s;  // another run owns the job now
    // Any other failure (a full disk, the database away) costs only a longer resume.
    if (!s.ok()) spdlog::warn("job {}: checkpoint not saved: {}", id, s.ToString());
    return absl::OkStatus();
  };
}

void JobManager::RunClaimed(std::shared_ptr<util::CancelToken> token, JobRecord job) {
  const std::string id = job.id;
  const int64_t epoch = job.lease_epoch;
  JobContext context{*token, [this, &id](double progress, const v1::JobMetrics& metrics) {
                       Report(id, progress, metrics);
                     }};
  if (options_.checkpoint_interval.count() > 0) AttachCheckpoints(id, epoch, &context);
  spdlog::info("job {} ({}) started", id, JobKindName(job.kind));
  const JobKind* kind = kinds_->Find(job.kind);
  absl::StatusOr<JobOutput> result =
      absl::InternalError(absl::StrCat("no runner for job kind '", JobKindName(job.kind), "'"));
  if (kind != nullptr && kind->run) {
    try {
      result = kind->run(job, context);
    } catch (const std::exception& e) {
      result = absl::InternalError(absl::StrCat("job crashed: ", e.what()));
    }
  }
  JobRecord final;
  bool cancel_requested = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && token->cancelled() && !result.ok() && !live_.at(id).cancel_requested) {
      // Interrupted by shutdown: left RUNNING in a store of its own, so the next start runs it
      // again; handed back to the queue of a shared one, for another server to run now.
      live_.erase(id);
      spdlog::info("job {} interrupted by shutdown", id);
      if (store_->shared()) {
        if (absl::Status s = store_->Release(id, epoch); !s.ok()) {
          spdlog::warn("job {}: cannot hand it back to the queue ({}); its lease will lapse", id,
                       s.ToString());
        }
      }
      return;
    }
    if (live_.at(id).lease_lost) {
      // Another run of the job owns it now; this one's end is not recorded.
      live_.erase(id);
      NotifyLocked(-1);
      spdlog::warn("job {}: run {} ended after losing its lease; its result is discarded", id,
                   epoch);
      return;
    }
    final = live_.at(id).job;
    cancel_requested = live_.at(id).cancel_requested;
    // Invariant: from here until the live record goes, readers read the store, which has the run
    // RUNNING until Finish commits and finished afterwards: no reader sees the end before it is
    // durable, nor RUNNING again after it has seen the end. A cancel from here on is too late;
    // one before it is honoured (below).
    live_.at(id).finishing = true;
  }
  if (result.ok() && cancel_requested) {
    // Cancel answered OK while the run was still working (a collect serialising its dataset, a
    // run that checks its token only now and then): an acknowledged cancel is honoured.
    result = absl::CancelledError("");
  }
  if (result.ok()) {
    if (absl::Status s = AdmitArtifactBytes(ArtifactBytes(*result), options_.admission); !s.ok()) {
      result = s;
    }
  }
  std::optional<std::string> artifact;
  final.end_time_ms = NowMs();
  ++final.version;
  if (result.ok()) {
    final.state = v1::SUCCEEDED;
    final.progress = 1.0;
    final.result = std::move(result->result);
    artifact = std::move(result->artifact);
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
  if (absl::Status s = store_->Finish(final, epoch, artifact); !s.ok()) {
    if (s.code() == absl::StatusCode::kAborted) {
      // Fencing: the job was claimed again (this server paused or lost the database past its
      // lease), so this late result is rejected and the newer run's stands.
      spdlog::warn("job {}: late result of run {} rejected: {}", id, epoch, s.ToString());
    } else if (artifact.has_value() &&
               (!store_->shared() || s.code() == absl::StatusCode::kResourceExhausted)) {
      // The result could not be stored (a full disk, say): the job fails for good, recorded
      // without an artifact, rather than staying RUNNING and running again at the next start.
      // A shared store's other errors (a database restart) are left to the lease: another run
      // commits the result once the database is back.
      spdlog::error("job {}: cannot store its result: {}", id, s.ToString());
      final.state = v1::FAILED;
      final.result.Clear();
      final.error = absl::StrCat("cannot store its result: ", s.message());
      final.error_code = static_cast<int>(s.code());
      if (absl::Status f = store_->Finish(final, epoch, std::nullopt); !f.ok()) {
        spdlog::error("job {}: cannot record its failure either: {}", id, f.ToString());
      }
    } else {
      spdlog::error("job {}: cannot record its end: {}", id, s.ToString());
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  live_.erase(id);
  NotifyLocked(-1);
}

}  // namespace xrl::server
