// In-memory fake of JobStore for unit tests of the job manager. Thread-safe.
#ifndef XRL_TESTS_SERVER_IN_MEMORY_JOB_STORE_H_
#define XRL_TESTS_SERVER_IN_MEMORY_JOB_STORE_H_

#include <algorithm>
#include <map>
#include <mutex>

#include "server/job_store.h"

namespace xrl::server {

class InMemoryJobStore final : public JobStore {
 public:
  absl::Status Put(const JobRecord& job) override {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_[job.id] = job;
    ++puts_;
    return absl::OkStatus();
  }
  absl::StatusOr<JobRecord> Get(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return absl::NotFoundError("no such job");
    return it->second;
  }
  absl::StatusOr<std::vector<JobRecord>> List() override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<JobRecord> out;
    for (const auto& [id, job] : jobs_) out.push_back(job);
    std::sort(out.begin(), out.end(),
              [](const JobRecord& a, const JobRecord& b) { return a.sequence < b.sequence; });
    return out;
  }
  absl::Status Delete(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    return jobs_.erase(id) ? absl::OkStatus() : absl::NotFoundError("no such job");
  }
  int puts() {
    std::lock_guard<std::mutex> lock(mu_);
    return puts_;
  }

 private:
  std::mutex mu_;
  std::map<std::string, JobRecord> jobs_;
  int puts_ = 0;
};

}  // namespace xrl::server

#endif  // XRL_TESTS_SERVER_IN_MEMORY_JOB_STORE_H_
