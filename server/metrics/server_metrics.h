// The /metrics page: xrld's state in Prometheus' text format. Jobs are counted from the store (the
// truth), live figures come from the job manager and the session manager, RPC figures from
// RpcMetrics. Names follow Prometheus' conventions (xrl_ prefix, base units, _total counters);
// a job is labelled job_id, since Prometheus gives `job` to the scrape job.
#ifndef XRL_SERVER_METRICS_SERVER_METRICS_H_
#define XRL_SERVER_METRICS_SERVER_METRICS_H_

#include <string>

#include "absl/status/statusor.h"
#include "server/job_manager.h"
#include "server/metrics/rpc_metrics.h"
#include "server/session_manager.h"

namespace xrl::server::metrics {

struct ServerMetricsSources {
  // Not owned; must outlive the ServerMetrics. `rpcs` may be null (no RPC series then).
  const JobManager* jobs = nullptr;
  const SessionManager* sessions = nullptr;
  const RpcMetrics* rpcs = nullptr;
  // Files whose sizes are reported (SQLite mode); empty: not reported (a shared store).
  std::string jobs_db;       // jobs.db; its -wal file is added
  std::string artifact_dir;  // every regular file directly in it
};

// Thread-safe (every call reads afresh).
class ServerMetrics {
 public:
  // Jobs scanned per exposition at most; beyond it the counts cover the oldest this many
  // (xrl_jobs_scan_truncated says so).
  static constexpr int kMaxScannedJobs = 1000000;

  explicit ServerMetrics(ServerMetricsSources sources) : sources_(std::move(sources)) {}

  // The whole exposition:
  //  xrl_jobs{kind,state}                 gauge: jobs in the store
  //  xrl_queue_length                     gauge: jobs QUEUED
  //  xrl_workers{pool}, xrl_workers_busy{pool}   gauges: pool = compute | coordinator
  //  xrl_job_duration_seconds{kind}       histogram: start to end of every finished job that ran
  //  xrl_job_progress_ratio{job_id,kind}     gauge: fraction done of each RUNNING job
  //  xrl_train_steps_per_second{job_id,env}  gauge: running train jobs
  //  xrl_train_recent_return{job_id,env}     gauge: their mean return over the last 100 episodes
  //  xrl_train_timesteps{job_id,env}       gauge: their environment steps so far
  //  xrl_rpc_handled_total, xrl_rpc_duration_seconds (RpcMetrics)
  //  xrl_sessions_open                    gauge
  //  xrl_store_size_bytes, xrl_artifacts_size_bytes   gauges (SQLite mode)
  //  process_resident_memory_bytes, process_cpu_seconds_total
  // Errors of the store are returned (the scrape fails rather than reporting zeros).
  absl::StatusOr<std::string> Render() const;

 private:
  const ServerMetricsSources sources_;
};

}  // namespace xrl::server::metrics

#endif  // XRL_SERVER_METRICS_SERVER_METRICS_H_
