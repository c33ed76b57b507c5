#include "server/http/curve_recorder.h"

#include <set>

#include "spdlog/spdlog.h"

namespace xrl::server::http {

CurveRecorder::CurveRecorder(const JobManager* jobs, std::chrono::milliseconds interval)
    : jobs_(jobs), interval_(interval) {}

CurveRecorder::~CurveRecorder() { Stop(); }

void CurveRecorder::Start() {
  std::lock_guard<std::mutex> lock(mu_);
  stopping_ = false;
  if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
}

void CurveRecorder::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::vector<v1::CurvePoint> CurveRecorder::Curve(const std::string& job_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = curves_.find(job_id);
  return it == curves_.end() ? std::vector<v1::CurvePoint>{} : it->second;
}

void CurveRecorder::Loop() {
  int64_t seen = jobs_->ChangeCount();
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      // At most one sample per interval, however often jobs change.
      if (stop_cv_.wait_for(lock, interval_, [this] { return stopping_; })) return;
    }
    // Woken by any change (or after a second, for runs of other servers sharing the store).
    seen = jobs_->WaitForAnyChange(seen, std::chrono::milliseconds(1000));
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return;
    }
    Sample();
  }
}

void CurveRecorder::Sample() {
  JobFilter filter;
  filter.kind = JobKindId::kTrain;
  filter.state = v1::RUNNING;
  filter.limit = kMaxJobs;
  filter.full = true;
  absl::StatusOr<JobPage> page = jobs_->List(filter);
  if (!page.ok()) {
    spdlog::debug("curve recorder: {}", page.status().ToString());
    return;
  }
  std::lock_guard<std::mutex> lock(mu_);
  std::set<std::string> running;
  for (const JobRecord& job : page->jobs) {
    running.insert(job.id);
    if (!job.metrics.has_train()) continue;
    const v1::TrainMetrics& m = job.metrics.train();
    // Until an episode has ended the mean return is a placeholder 0, not a figure.
    if (m.episodes() <= 0) continue;
    std::vector<v1::CurvePoint>& curve = curves_[job.id];
    if (m.timesteps() <= 0 || (!curve.empty() && curve.back().timesteps() >= m.timesteps())) {
      continue;
    }
    v1::CurvePoint point;
    point.set_timesteps(m.timesteps());
    point.set_mean_return(m.mean_return());
    curve.push_back(point);
    if (curve.size() > kMaxPoints) {
      // Invariant: the first and the latest point are kept.
      std::vector<v1::CurvePoint> thinned;
      for (size_t i = 0; i < curve.size(); i += 2) thinned.push_back(curve[i]);
      if (thinned.back().timesteps() != curve.back().timesteps()) thinned.push_back(curve.back());
      curve = std::move(thinned);
    }
  }
  for (auto it = curves_.begin(); it != curves_.end();) {
    it = running.count(it->first) ? std::next(it) : curves_.erase(it);
  }
}

}  // namespace xrl::server::http
