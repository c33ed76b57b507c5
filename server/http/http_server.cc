#include "server/http/http_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/http/static_assets.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"
// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen (reached through
// proto_convert.h) when Eigen comes after it.
#include <httplib.h>

#include "server/http/guarded_server.h"

namespace xrl::server::http {
namespace {

void Send(const HttpReply& reply, httplib::Response& res) {
  res.status = reply.status;
  res.set_content(reply.body, reply.content_type.c_str());
}

// The query parameters, each at most once (else 400 naming it).
std::optional<HttpReply> Params(const httplib::Request& req, QueryParams* out) {
  for (const auto& [name, value] : req.params) {
    if (!out->emplace(name, value).second) {
      return ErrorReply(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                     absl::StrCat(name.substr(0, 64), ": given more than once")));
    }
  }
  return std::nullopt;
}

// Splits "/api/v1/jobs/<id>[/<what>]" into id and what; false when the path has another shape.
bool JobPath(const std::string& path, std::string* id, std::string* what) {
  const std::string kPrefix = "/api/v1/jobs/";
  if (!absl::StartsWith(path, kPrefix)) return false;
  const std::string rest = path.substr(kPrefix.size());
  const size_t slash = rest.find('/');
  *id = rest.substr(0, slash);
  *what = slash == std::string::npos ? "" : rest.substr(slash + 1);
  return !id->empty() && what->find('/') == std::string::npos;
}

// 400 for a query parameter the route does not take.
HttpReply UnknownParam(const std::string& name) {
  return ErrorReply(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                 absl::StrCat(name.substr(0, 64), ": unknown query parameter")));
}

HttpReply NotFound(const std::string& path) {
  return ErrorReply(grpc::Status(grpc::StatusCode::NOT_FOUND,
                                 absl::StrCat("no such page: ", path.substr(0, 200))));
}

// httplib's own error pages (no route, 413, 414, 400) as JSON.
httplib::Server::HandlerResponse ErrorPage(const httplib::Request& req, httplib::Response& res) {
  // Replies of our routes keep their bodies.
  if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
  grpc::StatusCode code = grpc::StatusCode::INVALID_ARGUMENT;
  std::string message = absl::StrCat("bad request (HTTP ", res.status, ")");
  if (res.status == 404) {
    code = grpc::StatusCode::NOT_FOUND;
    message = absl::StrCat("no such page: ", req.path.substr(0, 200));
  } else if (res.status == 413) {
    code = grpc::StatusCode::RESOURCE_EXHAUSTED;
    message = "request body too large";
  } else if (res.status == 414) {
    message = "request URI too long";
  }
  const HttpReply reply = ErrorReply(grpc::Status(code, message));
  res.set_content(reply.body, reply.content_type.c_str());
  return httplib::Server::HandlerResponse::Handled;
}

}  // namespace

HttpServer::HttpServer(HttpServerOptions options, const TokenAuth* auth, DashboardApi* api,
                       const metrics::ServerMetrics* metrics)
    : options_(std::move(options)), auth_(auth), api_(api), metrics_(metrics) {}

HttpServer::~HttpServer() { Stop(); }

absl::Status HttpServer::Start() {
  const size_t colon = options_.listen.rfind(':');
  int port = -1;
  if (colon == std::string::npos || colon == 0 ||
      !absl::SimpleAtoi(options_.listen.substr(colon + 1), &port) || port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--http '", options_.listen, "': expected HOST:PORT"));
  }
  std::string host = options_.listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (absl::StatusOr<std::string> js = util::ReadFile(kChartJsPath); js.ok()) {
    chart_js_ = *std::move(js);
  } else {
    spdlog::warn("dashboard charts off: cannot read {} (Debian package libjs-chart.js)",
                 kChartJsPath);
  }
  ConnectionLimits limits;
  limits.header_timeout = options_.header_timeout;
  limits.max_connections =
      options_.max_connections > 0 ? options_.max_connections : std::max(1, options_.threads - 2);
  limits.max_per_client = options_.max_connections_per_client > 0
                              ? options_.max_connections_per_client
                              : std::max(1, limits.max_connections / 2);
  limits.max_requests_per_connection = options_.max_requests_per_connection;
  server_ = std::make_unique<GuardedServer>(limits);
  const int threads = options_.threads;
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_->set_payload_max_length(options_.max_body_bytes);
  server_->set_read_timeout(5, 0);
  server_->set_write_timeout(5, 0);
  server_->set_keep_alive_timeout(5);
  Routes();
  if (port == 0) {
    port = server_->bind_to_any_port(host);
    if (port < 0) port = 0;
  } else if (!server_->bind_to_port(host, port)) {
    port = 0;
  }
  if (port == 0) {
    return absl::UnavailableError(absl::StrCat("--http: cannot listen on '", options_.listen, "'"));
  }
  port_ = port;
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  return absl::OkStatus();
}

void HttpServer::Stop() {
  stopping_ = true;
  if (server_ != nullptr) server_->stop();
  if (thread_.joinable()) thread_.join();
}

void HttpServer::Routes() {
  server_->set_error_handler(httplib::Server::HandlerWithResponse(ErrorPage));
  // Open: liveness, and the page (which holds no data and asks for the token).
  server_->Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("ok\n", "text/plain; charset=utf-8");
  });
  server_->Get(R"(/|/static/.*)", [this](const httplib::Request& req, httplib::Response& res) {
    ServeStatic(req, res);
  });
  // Behind the token.
  server_->Get("/metrics", [this](const httplib::Request& req, httplib::Response& res) {
    if (Authorized(req, res)) ServeMetrics(res);
  });
  server_->Get("/api/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    if (!Authorized(req, res)) return;
    QueryParams params;
    if (auto bad = Params(req, &params)) return Send(*bad, res);
    Send(api_->ListJobs(params), res);
  });
  server_->Get("/api/v1/envs", [this](const httplib::Request& req, httplib::Response& res) {
    if (!Authorized(req, res)) return;
    QueryParams params;
    if (auto bad = Params(req, &params)) return Send(*bad, res);
    Send(api_->Envs(params), res);
  });
  server_->Get(R"(/api/v1/jobs/.*)", [this](const httplib::Request& req, httplib::Response& res) {
    if (Authorized(req, res)) ServeJob(req, res);
  });
  server_->Post("/api/v1/explain", [this](const httplib::Request& req, httplib::Response& res) {
    if (!Authorized(req, res)) return;
    if (!req.params.empty()) return Send(UnknownParam(req.params.begin()->first), res);
    Send(api_->Explain(req.body), res);
  });
}

bool HttpServer::Authorized(const httplib::Request& req, httplib::Response& res) const {
  if (auth_->Allows(req.get_header_value("Authorization"))) return true;
  res.set_header("WWW-Authenticate", "Bearer");
  Send(ErrorReply(grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                               "missing or invalid bearer token (Authorization: Bearer)")),
       res);
  return false;
}

void HttpServer::ServeMetrics(httplib::Response& res) const {
  absl::StatusOr<std::string> text = metrics_->Render();
  if (!text.ok()) {
    Send(ErrorReply(
             grpc::Status(grpc::StatusCode::UNAVAILABLE, std::string(text.status().message()))),
         res);
    return;
  }
  res.set_content(*std::move(text), "text/plain; version=0.0.4; charset=utf-8");
}

void HttpServer::ServeStatic(const httplib::Request& req, httplib::Response& res) const {
  // From a fixed table: `/static/<name>` never names a file on disk.
  const std::string name = req.path == "/" ? "index.html" : req.path.substr(8);
  if (name == "chart.min.js" && !chart_js_.empty()) {
    res.set_content(chart_js_, "text/javascript; charset=utf-8");
    return;
  }
  const StaticAsset* asset = FindEmbeddedAsset(name);
  if (asset == nullptr) {
    Send(NotFound(req.path), res);
    return;
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' blob: data:; style-src 'self' "
                 "'unsafe-inline'; frame-ancestors 'none'");
  res.set_content(std::string(asset->body), std::string(asset->content_type).c_str());
}

void HttpServer::ServeJob(const httplib::Request& req, httplib::Response& res) {
  std::string id, what;
  if (!JobPath(req.path, &id, &what)) return Send(NotFound(req.path), res);
  QueryParams params;
  if (auto bad = Params(req, &params)) return Send(*bad, res);
  if (what.empty()) return Send(api_->GetJob(id, params), res);
  if (what == "curve") return Send(api_->Curve(id, params), res);
  if (what == "rules") return Send(api_->Rules(id, params), res);
  if (what == "tree.svg") return Send(api_->TreeSvg(id, params), res);
  if (what == "report") return Send(api_->Report(id, params), res);
  if (what != "events") return Send(NotFound(req.path), res);
  if (!params.empty()) return Send(UnknownParam(params.begin()->first), res);
  StreamEvents(id, res);
}

void HttpServer::StreamEvents(const std::string& id, httplib::Response& res) {
  // Server-Sent Events: the job (full, as WatchJob sends it) whenever it changes, woken by the
  // same notifications WatchJob waits on, until it is done, the client leaves or xrld stops.
  absl::StatusOr<JobRecord> first = api_->jobs()->Get(id);
  if (!first.ok()) return Send(ErrorReply(ToGrpcStatus(first.status())), res);
  if (streams_.fetch_add(1) >= options_.max_streams) {
    streams_.fetch_sub(1);
    return Send(ErrorReply(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                        "too many event streams open; retry later")),
                res);
  }
  struct Stream {
    std::string id;
    int64_t sent = -1;
    std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
    std::optional<JobRecord> job;
  };
  auto stream = std::make_shared<Stream>();
  stream->id = id;
  stream->job = *std::move(first);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, stream](size_t, httplib::DataSink& sink) {
        if (stopping_) {
          sink.done();
          return true;
        }
        if (stream->job->version != stream->sent) {
          v1::Job message;
          ToProto(*stream->job, /*full=*/true, &message);
          const std::string event = absl::StrCat("event: job\ndata: ", ToJson(message), "\n\n");
          if (!sink.write(event.data(), event.size())) return false;
          stream->sent = stream->job->version;
          stream->last_write = std::chrono::steady_clock::now();
        }
        if (stream->job->done()) {
          sink.done();
          return true;
        }
        // A comment now and then: a closed connection fails the write and ends the stream.
        if (std::chrono::steady_clock::now() - stream->last_write > std::chrono::seconds(5)) {
          if (!sink.write(": keep-alive\n\n", 14)) return false;
          stream->last_write = std::chrono::steady_clock::now();
        }
        absl::StatusOr<JobRecord> next =
            api_->jobs()->WaitForChange(stream->id, stream->sent, std::chrono::milliseconds(500));
        if (!next.ok()) {
          const std::string event = absl::StrCat(
              "event: error\ndata: ", ErrorReply(ToGrpcStatus(next.status())).body, "\n\n");
          sink.write(event.data(), event.size());
          sink.done();
          return true;
        }
        stream->job = *std::move(next);
        return true;
      },
      [this](bool) { streams_.fetch_sub(1); });
}

}  // namespace xrl::server::http
