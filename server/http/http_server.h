// xrld's HTTP port (--http HOST:PORT): /healthz, /metrics in Prometheus' text format, the
// dashboard (/, /static/*) and its JSON API (/api/v1/*, DashboardApi), with a job's changes
// streamed as Server-Sent Events. Read-only but for explanations. The bearer token of
// --auth-token-file protects /metrics and /api/*; /healthz and the static page (which holds no
// data and asks for the token) stay open.
//
// Built on cpp-httplib (Debian's libcpp-httplib-dev 0.11) rather than civetweb: a C++ API with
// per-route handlers and a chunked content provider (what Server-Sent Events need), a bounded
// thread pool, request size and URI limits, and no configuration files or options strings; it is
// a compiled library in Debian, so xrld only includes its header.
#ifndef XRL_SERVER_HTTP_HTTP_SERVER_H_
#define XRL_SERVER_HTTP_HTTP_SERVER_H_

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "server/auth.h"
#include "server/http/dashboard_api.h"
#include "server/metrics/server_metrics.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace xrl::server::http {

struct HttpServerOptions {
  std::string listen;  // HOST:PORT; port 0 picks a free one
  // Requests whose body (or declared Content-Length) exceeds this are refused with 413.
  size_t max_body_bytes = 64 << 10;
  // Connections served at once; Server-Sent Event streams hold one each.
  int threads = 16;
  // Event streams open at once at most (503 beyond), so streams never take every thread.
  int max_streams = 8;
  // A request's headers must arrive within this long of its first byte (slowloris); the
  // connection is closed otherwise.
  std::chrono::milliseconds header_timeout{10000};
  // Connections served at once in total (0: threads - 2, so that a refusal finds a thread) and
  // from one client address (0: half the total); 503 beyond.
  int max_connections = 0;
  int max_connections_per_client = 0;
  // Requests one kept-alive connection may make before it is closed.
  int max_requests_per_connection = 100;
};

// Thread-safe. Start once, Stop once (also done by the destructor).
class HttpServer {
 public:
  // All pointers must outlive the server.
  HttpServer(HttpServerOptions options, const TokenAuth* auth, DashboardApi* api,
             const metrics::ServerMetrics* metrics);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and starts serving on a thread. InvalidArgument for a malformed address, Unavailable
  // when it cannot bind.
  absl::Status Start();
  // Stops accepting, ends open event streams and joins the threads.
  void Stop();
  int port() const { return port_; }

 private:
  // The route table: each path to the handler below that serves it.
  void Routes();
  // True when `req` carries the token; otherwise answers 401 (with WWW-Authenticate) and is false.
  bool Authorized(const httplib::Request& req, httplib::Response& res) const;
  // GET /metrics: Prometheus' text format (503 when the store cannot be read).
  void ServeMetrics(httplib::Response& res) const;
  // GET / and /static/<name>: the dashboard's embedded files (404 for any other name).
  void ServeStatic(const httplib::Request& req, httplib::Response& res) const;
  // GET /api/v1/jobs/<id>[/curve|rules|tree.svg|report|events].
  void ServeJob(const httplib::Request& req, httplib::Response& res);
  // GET /api/v1/jobs/<id>/events: the job as Server-Sent Events until it is done (at most
  // options_.max_streams at once, 503 beyond).
  void StreamEvents(const std::string& id, httplib::Response& res);

  const HttpServerOptions options_;
  const TokenAuth* const auth_;
  DashboardApi* const api_;
  const metrics::ServerMetrics* const metrics_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> streams_{0};
  std::atomic<bool> stopping_{false};
  std::string chart_js_;  // Chart.js, read at Start (empty when libjs-chart.js is missing)
};

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_HTTP_SERVER_H_
