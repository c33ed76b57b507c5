#include "server/watch_limits.h"

#include <algorithm>

#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace xrl::server {

absl::StatusOr<WatchLimits> WatchLimits::Resolve(int max_rpc_threads) const {
  WatchLimits out = *this;
  const int most = max_rpc_threads - kReservedUnaryThreads;
  if (out.max_streams == 0) out.max_streams = std::max(1, max_rpc_threads / 2);
  if (out.max_streams < 1 || out.max_streams > most) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-watch-streams ", out.max_streams, " is out of range: allowed 1..", most,
                     " (--max-rpc-threads ", max_rpc_threads, " minus ", kReservedUnaryThreads,
                     " threads kept for unary calls)"));
  }
  if (out.max_per_client == 0) out.max_per_client = std::max(1, out.max_streams / 4);
  if (out.max_per_client < 1 || out.max_per_client > out.max_streams) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-watch-streams-per-client ", out.max_per_client,
                     " is out of range: allowed 1..", out.max_streams, " (--max-watch-streams)"));
  }
  if (out.max_lifetime.count() < 1 || out.max_lifetime.count() > 86400) {
    return absl::InvalidArgumentError(absl::StrCat("--max-watch-seconds ", out.max_lifetime.count(),
                                                   " is out of range: allowed 1..86400"));
  }
  return out;
}

absl::Status WatchAdmission::Acquire(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  if (open_ >= limits_.max_streams) {
    return absl::ResourceExhaustedError(
        absl::StrCat("too many WatchJob streams open on this server (", limits_.max_streams,
                     ", xrld --max-watch-streams); poll with GetJob or retry later"));
  }
  int& mine = clients_[client];
  if (mine >= limits_.max_per_client) {
    if (mine == 0) clients_.erase(client);
    return absl::ResourceExhaustedError(
        absl::StrCat("too many WatchJob streams open from this client (", limits_.max_per_client,
                     ", xrld --max-watch-streams-per-client); close some or poll with GetJob"));
  }
  ++mine;
  ++open_;
  return absl::OkStatus();
}

void WatchAdmission::Release(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  --open_;
  auto it = clients_.find(client);
  if (it != clients_.end() && --it->second <= 0) clients_.erase(it);
}

std::string WatchAdmission::ClientAddress(const std::string& peer) {
  if (!absl::StartsWith(peer, "ipv4:") && !absl::StartsWith(peer, "ipv6:")) return peer;
  const size_t colon = peer.rfind(':');
  // "ipv4:" has its own colon at 4; a port follows a later one.
  return colon > 4 ? peer.substr(0, colon) : peer;
}

}  // namespace xrl::server
