// The training curves of running train jobs as the dashboard draws them: a thread follows the job
// manager's change notifications (those WatchJob waits on) and appends each running train job's
// (timesteps, mean return) whenever its timesteps grow, from the first report after an episode
// has ended (before it the mean return is no figure: nothing is recorded). A running job's
// TrainMetrics holds only the latest point and its TrainResult.curve exists only once it is done;
// this fills the gap so a page opened mid-training shows the curve so far. In memory only, running
// jobs only, bounded.
#ifndef XRL_SERVER_HTTP_CURVE_RECORDER_H_
#define XRL_SERVER_HTTP_CURVE_RECORDER_H_

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/job_manager.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::server::http {

// Thread-safe.
class CurveRecorder {
 public:
  // Points kept per job; past it every other point is dropped (the curve keeps its shape).
  static constexpr size_t kMaxPoints = 1000;
  // Running train jobs followed at once (the oldest running ones).
  static constexpr int kMaxJobs = 256;

  // `jobs` must outlive the recorder. Samples at most every `interval`.
  explicit CurveRecorder(const JobManager* jobs,
                         std::chrono::milliseconds interval = std::chrono::milliseconds(100));
  ~CurveRecorder();  // stops the thread
  CurveRecorder(const CurveRecorder&) = delete;
  CurveRecorder& operator=(const CurveRecorder&) = delete;

  void Start();
  void Stop();  // idempotent

  // The points recorded for `job_id` (empty when it is not a running train job).
  std::vector<v1::CurvePoint> Curve(const std::string& job_id) const;

 private:
  void Loop();
  void Sample();

  const JobManager* const jobs_;
  const std::chrono::milliseconds interval_;
  mutable std::mutex mu_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;                                      // guarded by mu_
  std::map<std::string, std::vector<v1::CurvePoint>> curves_;  // guarded by mu_
  std::thread thread_;
};

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_CURVE_RECORDER_H_
