// Counts and latencies of the gRPC calls xrld serves, per method and status code, recorded by a
// server interceptor (registered on the ServerBuilder) and written into /metrics.
#ifndef XRL_SERVER_METRICS_RPC_METRICS_H_
#define XRL_SERVER_METRICS_RPC_METRICS_H_

#include <grpcpp/support/server_interceptor.h>

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>

#include "server/metrics/prometheus_text.h"

namespace xrl::server::metrics {

// Thread-safe.
class RpcMetrics {
 public:
  // At most this many distinct methods get their own series; later ones count as "other" (a
  // client can name any method, so the label set stays bounded).
  static constexpr int kMaxMethods = 128;

  // One finished call: `method` as gRPC names it ("/xrl.v1.JobService/GetJob").
  void Record(const std::string& method, grpc::StatusCode code, double seconds);
  // xrl_rpc_handled_total{method,code} and xrl_rpc_duration_seconds{method,code}.
  void Write(PrometheusWriter* out) const;

  // An interceptor factory recording every call into this object, which must outlive the server.
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> InterceptorFactory();

 private:
  mutable std::mutex mu_;
  // Key: (method without the leading '/', code name). Guarded by mu_.
  std::map<std::pair<std::string, std::string>, Histogram> calls_;
  std::set<std::string> methods_;  // guarded by mu_; the methods with their own series
};

// "OK", "INVALID_ARGUMENT", ... (gRPC's canonical names).
std::string StatusCodeName(grpc::StatusCode code);

}  // namespace xrl::server::metrics

#endif  // XRL_SERVER_METRICS_RPC_METRICS_H_
