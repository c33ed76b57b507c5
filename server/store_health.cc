#include "server/store_health.h"

#include <spdlog/spdlog.h>

namespace xrl::server {

StoreHealth::StoreHealth(JobStore* store, grpc::HealthCheckServiceInterface* health,
                         std::chrono::milliseconds interval)
    : store_(store), health_(health), interval_(interval), thread_([this] { Loop(); }) {}

StoreHealth::~StoreHealth() { Stop(); }

void StoreHealth::RequestStop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
}

void StoreHealth::Stop() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
}

void StoreHealth::Loop() {
  // Invariant: `serving` is what the health service was last told (SERVING at the start).
  bool serving = true;
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    lock.unlock();
    const absl::Status ping = store_->Ping();
    lock.lock();
    if (stopping_) break;
    if (ping.ok() != serving) {
      serving = ping.ok();
      health_->SetServingStatus(serving);
      if (serving) {
        spdlog::info("job store reachable again: SERVING");
      } else {
        spdlog::warn("job store unreachable, NOT_SERVING: {}", ping.ToString());
      }
    }
    cv_.wait_for(lock, interval_, [&] { return stopping_; });
  }
}

}  // namespace xrl::server
