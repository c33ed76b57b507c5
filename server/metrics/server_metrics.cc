#include "server/metrics/server_metrics.h"

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <utility>

#include "server/job_kind.h"

namespace xrl::server::metrics {
namespace {

// Resident set size in bytes from /proc/self/statm (0 when it cannot be read).
double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
}

double FileBytes(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ec ? 0.0 : static_cast<double>(size);
}

double DirectoryBytes(const std::string& dir) {
  double total = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir, ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec)) total += FileBytes(it->path().string());
  }
  return total;
}

// What one scan of the store finds.
struct JobCounts {
  std::map<std::pair<std::string, std::string>, int64_t> by_kind_state;
  std::map<std::string, Histogram> durations;  // by kind
  bool truncated = false;
};

absl::StatusOr<JobCounts> ScanJobs(const JobManager& jobs) {
  JobCounts counts;
  // Every state of every kind appears, so series exist (as 0) before the first such job.
  for (JobKindId id : {JobKindId::kTrain, JobKindId::kCollect, JobKindId::kDistill,
                       JobKindId::kEvaluate, JobKindId::kPipeline, JobKindId::kUpload}) {
    const std::string kind(JobKindName(id));
    for (v1::JobState state : {v1::QUEUED, v1::RUNNING, v1::SUCCEEDED, v1::FAILED, v1::CANCELLED}) {
      counts.by_kind_state[{kind, JobStateName(state)}] = 0;
    }
    counts.durations.emplace(kind, Histogram(JobDurationBuckets()));
  }
  JobFilter filter;
  filter.limit = 1000;
  filter.full = false;
  int scanned = 0;
  while (true) {
    absl::StatusOr<JobPage> page = jobs.List(filter);
    if (!page.ok()) return page.status();
    for (const JobRecord& job : page->jobs) {
      const std::string kind(JobKindName(job.kind));
      ++counts.by_kind_state[{kind, JobStateName(job.state)}];
      if (job.done() && job.start_time_ms > 0 && job.end_time_ms >= job.start_time_ms) {
        auto it = counts.durations.find(kind);
        if (it == counts.durations.end()) {
          it = counts.durations.emplace(kind, Histogram(JobDurationBuckets())).first;
        }
        it->second.Observe((job.end_time_ms - job.start_time_ms) / 1000.0);
      }
    }
    scanned += static_cast<int>(page->jobs.size());
    if (page->next_after == 0) break;
    if (scanned >= ServerMetrics::kMaxScannedJobs) {
      counts.truncated = true;
      break;
    }
    filter.after_sequence = page->next_after;
  }
  return counts;
}

// The RUNNING jobs' live figures.
absl::Status WriteRunning(const JobManager& jobs, PrometheusWriter* out) {
  JobFilter filter;
  filter.state = v1::RUNNING;
  filter.limit = 1000;
  filter.full = true;
  absl::StatusOr<JobPage> page = jobs.List(filter);
  if (!page.ok()) return page.status();
  out->Family("xrl_job_progress_ratio", "gauge", "Fraction done (0..1) of each running job.");
  for (const JobRecord& job : page->jobs) {
    out->Sample("xrl_job_progress_ratio", {{"job_id", job.id}, {"kind", JobKindName(job.kind)}},
                job.progress);
  }
  struct Figure {
    const char* name;
    const char* help;
    double (*get)(const v1::TrainMetrics&);
  };
  const Figure figures[] = {
      {"xrl_train_steps_per_second", "Environment steps per second of each running train job.",
       [](const v1::TrainMetrics& m) { return m.steps_per_second(); }},
      {"xrl_train_recent_return",
       "Mean undiscounted return over the last 100 training episodes of each running train job.",
       [](const v1::TrainMetrics& m) { return m.mean_return(); }},
      {"xrl_train_timesteps", "Environment steps trained so far by each running train job.",
       [](const v1::TrainMetrics& m) { return static_cast<double>(m.timesteps()); }},
  };
  for (const Figure& figure : figures) {
    out->Family(figure.name, "gauge", figure.help);
    for (const JobRecord& job : page->jobs) {
      if (job.kind != JobKindId::kTrain || !job.metrics.has_train()) continue;
      out->Sample(figure.name, {{"job_id", job.id}, {"env", job.spec.train().env_id()}},
                  figure.get(job.metrics.train()));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> ServerMetrics::Render() const {
  absl::StatusOr<JobCounts> counts = ScanJobs(*sources_.jobs);
  if (!counts.ok()) return counts.status();
  PrometheusWriter out;
  out.Family("xrl_jobs", "gauge", "Jobs in the store, by kind and state.");
  int64_t queued = 0;
  for (const auto& [key, n] : counts->by_kind_state) {
    out.Sample("xrl_jobs", {{"kind", key.first}, {"state", key.second}}, static_cast<double>(n));
    if (key.second == "QUEUED") queued += n;
  }
  out.Family("xrl_jobs_scan_truncated", "gauge",
             "1 when the store held more jobs than one scrape counts.");
  out.Sample("xrl_jobs_scan_truncated", {}, counts->truncated ? 1 : 0);
  out.Family("xrl_queue_length", "gauge", "Jobs waiting to run.");
  out.Sample("xrl_queue_length", {}, static_cast<double>(queued));

  const JobManager::PoolUsage compute = sources_.jobs->Usage(/*coordinator=*/false);
  const JobManager::PoolUsage coordinator = sources_.jobs->Usage(/*coordinator=*/true);
  out.Family("xrl_workers", "gauge", "Job threads of this server, by pool.");
  out.Sample("xrl_workers", {{"pool", "compute"}}, compute.threads);
  out.Sample("xrl_workers", {{"pool", "coordinator"}}, coordinator.threads);
  out.Family("xrl_workers_busy", "gauge", "Job threads of this server running a job, by pool.");
  out.Sample("xrl_workers_busy", {{"pool", "compute"}}, compute.busy);
  out.Sample("xrl_workers_busy", {{"pool", "coordinator"}}, coordinator.busy);

  out.Family("xrl_job_duration_seconds", "histogram",
             "Run time (start to end) of the finished jobs in the store, by kind.");
  for (const auto& [kind, histogram] : counts->durations) {
    histogram.Write("xrl_job_duration_seconds", {{"kind", kind}}, &out);
  }
  if (absl::Status s = WriteRunning(*sources_.jobs, &out); !s.ok()) return s;
  if (sources_.rpcs != nullptr) sources_.rpcs->Write(&out);

  out.Family("xrl_sessions_open", "gauge", "Environment sessions open.");
  out.Sample("xrl_sessions_open", {}, sources_.sessions != nullptr ? sources_.sessions->size() : 0);
  if (!sources_.jobs_db.empty()) {
    out.Family("xrl_store_size_bytes", "gauge", "Size of the job database (with its WAL).");
    out.Sample("xrl_store_size_bytes", {},
               FileBytes(sources_.jobs_db) + FileBytes(sources_.jobs_db + "-wal"));
  }
  if (!sources_.artifact_dir.empty()) {
    out.Family("xrl_artifacts_size_bytes", "gauge", "Total size of the artifact files.");
    out.Sample("xrl_artifacts_size_bytes", {}, DirectoryBytes(sources_.artifact_dir));
  }
  out.Family("process_resident_memory_bytes", "gauge", "Resident memory size in bytes.");
  out.Sample("process_resident_memory_bytes", {}, ResidentBytes());
  out.Family("process_cpu_seconds_total", "counter", "User and system CPU time spent.");
  out.Sample("process_cpu_seconds_total", {}, CpuSeconds());
  return out.text();
}

}  // namespace xrl::server::metrics
