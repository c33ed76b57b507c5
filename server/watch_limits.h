// Bounds on JobService.WatchJob streams, so that streams never starve unary calls: each open
// stream holds one of the gRPC server's --max-rpc-threads threads for as long as it lasts.
#ifndef XRL_SERVER_WATCH_LIMITS_H_
#define XRL_SERVER_WATCH_LIMITS_H_

#include <chrono>
#include <map>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::server {

struct WatchLimits {
  // Streams open at once on the server (--max-watch-streams, 1..4088), at most --max-rpc-threads
  // minus kReservedUnaryThreads: those threads stay free for unary calls whatever the streams do.
  // 0: half of --max-rpc-threads.
  int max_streams = 0;
  // Streams open at once from one client address (--max-watch-streams-per-client, 1..4088; 0:
  // a quarter of max_streams, at least 1), so one client cannot take every stream.
  int max_per_client = 0;
  // A stream ends (OK, the job not done) after this long (--max-watch-seconds, 1..86400); the
  // client watches again (xrlctl does, skipping the versions it has seen).
  std::chrono::seconds max_lifetime{600};

  static constexpr int kReservedUnaryThreads = 8;

  // The limits with the automatic values resolved for `max_rpc_threads`; INVALID_ARGUMENT naming
  // the flag and its range otherwise.
  absl::StatusOr<WatchLimits> Resolve(int max_rpc_threads) const;
};

// Counts open streams, per server and per client address. Thread-safe.
class WatchAdmission {
 public:
  // `limits` resolved (WatchLimits::Resolve).
  explicit WatchAdmission(const WatchLimits& limits) : limits_(limits) {}

  // Takes a place for a stream from `client` (an address, its port removed: ClientAddress), or
  // RESOURCE_EXHAUSTED naming the limit and its flag. Every OK is paired with one Release.
  absl::Status Acquire(const std::string& client);
  void Release(const std::string& client);

  const WatchLimits& limits() const { return limits_; }

  // "ipv4:127.0.0.1:5000" -> "ipv4:127.0.0.1", "ipv6:[::1]:5000" -> "ipv6:[::1]"; other peers
  // (in-process, unix sockets) as they are.
  static std::string ClientAddress(const std::string& peer);

 private:
  const WatchLimits limits_;
  std::mutex mu_;
  int open_ = 0;                        // guarded by mu_
  std::map<std::string, int> clients_;  // open streams per client; guarded by mu_
};

}  // namespace xrl::server

#endif  // XRL_SERVER_WATCH_LIMITS_H_
