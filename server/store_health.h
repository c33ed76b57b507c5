// Health follows the store: a thread pings the job store once a second and sets the gRPC health
// service NOT_SERVING while it cannot be reached (SERVING again once it can), logging each change.
#ifndef XRL_SERVER_STORE_HEALTH_H_
#define XRL_SERVER_STORE_HEALTH_H_

#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "server/job_store.h"

namespace xrl::server {

// Thread-safe. `store` and `health` must outlive the monitor; the destructor stops it.
class StoreHealth {
 public:
  StoreHealth(JobStore* store, grpc::HealthCheckServiceInterface* health,
              std::chrono::milliseconds interval = std::chrono::seconds(1));
  ~StoreHealth();
  StoreHealth(const StoreHealth&) = delete;
  StoreHealth& operator=(const StoreHealth&) = delete;

  // Asks the thread to end without waiting for it (a ping under way finishes first).
  void RequestStop();
  // RequestStop, then joins the thread. Idempotent.
  void Stop();

 private:
  void Loop();

  JobStore* const store_;
  grpc::HealthCheckServiceInterface* const health_;
  const std::chrono::milliseconds interval_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
  std::thread thread_;
};

}  // namespace xrl::server

#endif  // XRL_SERVER_STORE_HEALTH_H_
