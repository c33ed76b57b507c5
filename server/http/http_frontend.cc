#include "server/http/http_frontend.h"

namespace xrl::server::http {

HttpFrontend::HttpFrontend(const HttpFrontendOptions& options, JobManager* jobs,
                           const ArtifactStore* artifacts, const SessionManager* sessions,
                           const TokenAuth* auth, const metrics::RpcMetrics* rpcs)
    : curves_(jobs),
      api_(jobs, artifacts, &curves_, options.tmp_dir),
      metrics_({.jobs = jobs,
                .sessions = sessions,
                .rpcs = rpcs,
                .jobs_db = options.jobs_db,
                .artifact_dir = options.artifact_dir}),
      server_({.listen = options.listen}, auth, &api_, &metrics_) {}

HttpFrontend::~HttpFrontend() { Stop(); }

absl::StatusOr<std::unique_ptr<HttpFrontend>> HttpFrontend::Start(
    const HttpFrontendOptions& options, JobManager* jobs, const ArtifactStore* artifacts,
    const SessionManager* sessions, const TokenAuth* auth, const metrics::RpcMetrics* rpcs) {
  std::unique_ptr<HttpFrontend> frontend(
      new HttpFrontend(options, jobs, artifacts, sessions, auth, rpcs));
  if (absl::Status s = frontend->server_.Start(); !s.ok()) return s;
  frontend->curves_.Start();
  return frontend;
}

void HttpFrontend::Stop() {
  server_.Stop();
  curves_.Stop();
}

}  // namespace xrl::server::http
