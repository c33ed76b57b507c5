// Everything behind xrld --http, assembled: the curve recorder, the dashboard API, the metrics
// page and the HTTP server, started and stopped together (main.cc holds one of these).
#ifndef XRL_SERVER_HTTP_HTTP_FRONTEND_H_
#define XRL_SERVER_HTTP_HTTP_FRONTEND_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/http/curve_recorder.h"
#include "server/http/dashboard_api.h"
#include "server/http/http_server.h"
#include "server/job_manager.h"
#include "server/metrics/rpc_metrics.h"
#include "server/metrics/server_metrics.h"
#include "server/session_manager.h"

namespace xrl::server::http {

struct HttpFrontendOptions {
  std::string listen;   // --http HOST:PORT
  std::string tmp_dir;  // scratch space (tree drawings)
  // Reported sizes (SQLite mode); empty: not reported.
  std::string jobs_db;
  std::string artifact_dir;
};

// Thread-safe; Stop (or destruction) before the job manager stops.
class HttpFrontend {
 public:
  // Every pointer must outlive the frontend; `rpcs` may be null.
  static absl::StatusOr<std::unique_ptr<HttpFrontend>> Start(
      const HttpFrontendOptions& options, JobManager* jobs, const ArtifactStore* artifacts,
      const SessionManager* sessions, const TokenAuth* auth, const metrics::RpcMetrics* rpcs);
  ~HttpFrontend();

  int port() const { return server_.port(); }
  void Stop();  // idempotent

 private:
  HttpFrontend(const HttpFrontendOptions& options, JobManager* jobs, const ArtifactStore* artifacts,
               const SessionManager* sessions, const TokenAuth* auth,
               const metrics::RpcMetrics* rpcs);

  CurveRecorder curves_;
  DashboardApi api_;
  metrics::ServerMetrics metrics_;
  HttpServer server_;
};

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_HTTP_FRONTEND_H_
