#include "server/metrics/rpc_metrics.h"

#include <chrono>

namespace xrl::server::metrics {
namespace {

// One per call: created when the call arrives, records when its status is sent.
class RecordingInterceptor : public grpc::experimental::Interceptor {
 public:
  RecordingInterceptor(RpcMetrics* metrics, std::string method)
      : metrics_(metrics), method_(std::move(method)), start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
      metrics_->Record(method_, status.error_code(), elapsed.count());
    }
    methods->Proceed();
  }

 private:
  RpcMetrics* const metrics_;
  const std::string method_;
  const std::chrono::steady_clock::time_point start_;
};

class RecordingFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RecordingFactory(RpcMetrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RecordingInterceptor(metrics_, info->method() != nullptr ? info->method() : "");
  }

 private:
  RpcMetrics* const metrics_;
};

}  // namespace

std::string StatusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN";
  }
}

void RpcMetrics::Record(const std::string& method, grpc::StatusCode code, double seconds) {
  std::string name = !method.empty() && method[0] == '/' ? method.substr(1) : method;
  std::lock_guard<std::mutex> lock(mu_);
  if (methods_.count(name) == 0) {
    if (static_cast<int>(methods_.size()) >= kMaxMethods) {
      name = "other";
    } else {
      methods_.insert(name);
    }
  }
  auto key = std::make_pair(std::move(name), StatusCodeName(code));
  auto it = calls_.find(key);
  if (it == calls_.end()) it = calls_.emplace(key, Histogram(LatencyBuckets())).first;
  it->second.Observe(seconds);
}

void RpcMetrics::Write(PrometheusWriter* out) const {
  std::lock_guard<std::mutex> lock(mu_);
  out->Family("xrl_rpc_handled_total", "counter",
              "gRPC calls completed, by method and status code.");
  for (const auto& [key, histogram] : calls_) {
    out->Sample("xrl_rpc_handled_total", {{"method", key.first}, {"code", key.second}},
                static_cast<double>(histogram.count()));
  }
  out->Family("xrl_rpc_duration_seconds", "histogram",
              "gRPC call latency from arrival to status, by method and status code.");
  for (const auto& [key, histogram] : calls_) {
    histogram.Write("xrl_rpc_duration_seconds", {{"method", key.first}, {"code", key.second}}, out);
  }
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
RpcMetrics::InterceptorFactory() {
  return std::make_unique<RecordingFactory>(this);
}

}  // namespace xrl::server::metrics
