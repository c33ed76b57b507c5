// xrld: the xrl gRPC server.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "core/util/file_io.h"
#include "server/artifact_service.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/environment_service.h"
#include "server/job_manager.h"
#include "server/job_service.h"
#include "server/jobs/job_kinds.h"
#include "server/server_options.h"
#include "server/session_manager.h"
#include "server/sqlite_job_store.h"

namespace {

// Writes `port` to `path` via a temporary file and rename, so readers never see a partial file.
bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

int Run(const xrl::server::ServerOptions& options) {
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  const std::string data_dir =
      options.data_dir.empty() ? xrl::server::DefaultDataDir() : options.data_dir;
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    spdlog::critical("cannot create --data-dir '{}': {}", data_dir, ec.message());
    return 1;
  }

  // SIGINT/SIGTERM are taken by a dedicated thread (blocked everywhere else, inherited by gRPC's
  // threads), which shuts the server down gracefully.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  xrl::server::TokenAuth auth;
  if (!options.auth_token_file.empty()) {
    absl::StatusOr<xrl::server::TokenAuth> loaded =
        xrl::server::TokenAuth::FromFile(options.auth_token_file);
    if (!loaded.ok()) {
      spdlog::critical("--auth-token-file: {}", loaded.status().ToString());
      return 1;
    }
    auth = *std::move(loaded);
  }
  xrl::server::SessionManager sessions(options.sessions);
  xrl::server::EnvironmentServiceImpl environment_service(&sessions, &auth);

  // Jobs and their artifacts persist under the data dir; unfinished jobs re-run after a restart.
  const std::string artifact_dir = data_dir + "/artifacts";
  const std::string scratch_dir = data_dir + "/scratch";
  for (const std::string& dir : {artifact_dir, scratch_dir}) {
    std::filesystem::create_directories(dir, ec);
    if (ec) {
      spdlog::critical("cannot create '{}': {}", dir, ec.message());
      return 1;
    }
  }
  absl::StatusOr<std::unique_ptr<xrl::server::SqliteJobStore>> store =
      xrl::server::SqliteJobStore::Open(data_dir + "/jobs.db");
  if (!store.ok()) {
    spdlog::critical("{}", store.status().ToString());
    return 1;
  }
  const xrl::server::ArtifactStore artifacts(artifact_dir);
  xrl::server::JobKindRegistry kinds;
  xrl::server::JobManager jobs(store->get(), &kinds,
                               {.workers = options.workers, .max_queued = options.max_queued_jobs});
  xrl::server::jobs::RegisterJobKinds(&kinds, &jobs, &artifacts, {.tmp_dir = scratch_dir});
  if (absl::Status s = jobs.Start(); !s.ok()) {
    spdlog::critical("cannot start the job manager: {}", s.ToString());
    return 1;
  }
  xrl::server::JobServiceImpl job_service(&jobs, &artifacts, &auth);
  xrl::server::ArtifactServiceImpl artifact_service(&jobs, &artifacts, &auth);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!options.tls_cert.empty()) {
    absl::StatusOr<std::string> cert = xrl::util::ReadFile(options.tls_cert);
    absl::StatusOr<std::string> key = xrl::util::ReadFile(options.tls_key);
    if (!cert.ok() || !key.ok()) {
      spdlog::critical("cannot read --tls-cert / --tls-key");
      return 1;
    }
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({*key, *cert});
    credentials = grpc::SslServerCredentials(ssl);
  }
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, credentials, &port);
  builder.RegisterService(&environment_service);
  builder.RegisterService(&job_service);
  builder.RegisterService(&artifact_service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    spdlog::critical("cannot listen on '{}'", options.listen);
    return 1;
  }
  const std::string host = options.listen.substr(0, options.listen.rfind(':'));
  spdlog::info("xrld listening on {}:{} data_dir={} auth={} tls={}", host, port, data_dir,
               auth.enabled() ? "bearer token" : "none", options.tls_cert.empty() ? "off" : "on");
  if (!options.port_file.empty() && !WritePortFile(options.port_file, port)) {
    spdlog::critical("cannot write --port-file '{}'", options.port_file);
    server->Shutdown();
    return 1;
  }

  std::thread signal_thread([&] {
    int signo = 0;
    sigwait(&signals, &signo);
    spdlog::info("received signal {}, shutting down", signo);
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  });
  server->Wait();
  signal_thread.join();
  jobs.Shutdown();
  spdlog::info("xrld stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  xrl::server::ServerOptions options;
  CLI::App app{"xrld: the xrl explainable-RL job server"};
  app.add_option("--listen", options.listen, "gRPC listen address HOST:PORT (port 0: any free)")
      ->capture_default_str();
  app.add_option("--data-dir", options.data_dir,
                 "Directory for persistent state (default $XDG_DATA_HOME/xrl or "
                 "~/.local/share/xrl)");
  app.add_option("--port-file", options.port_file, "Write the chosen port to this file");
  app.add_option("--log-level", options.log_level, "trace|debug|info|warn|error|critical|off")
      ->capture_default_str();
  app.add_option("--max-sessions", options.sessions.max_sessions,
                 "Cap on open environment sessions (1..1000000)")
      ->capture_default_str();
  app.add_option("--auth-token-file", options.auth_token_file,
                 "Require 'authorization: Bearer <token>' with the token in this file "
                 "(health checks stay open)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", options.tls_cert, "PEM certificate chain: serve TLS")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.tls_key, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_option("--workers", options.workers, "Job worker threads (0 = one per core, max 64)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_option("--max-queued-jobs", options.max_queued_jobs, "Bound on queued jobs (1..1000000)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  int64_t idle_seconds = options.sessions.idle_timeout.count();
  app.add_option("--session-idle-timeout", idle_seconds,
                 "Seconds after which an unused session is closed (>= 1)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  options.sessions.idle_timeout = std::chrono::seconds(idle_seconds);
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::cerr << "xrld: " << s.message() << "\n";
    return 2;
  }
  try {
    return Run(options);
  } catch (const std::exception& e) {
    spdlog::critical("fatal: {}", e.what());
    return 1;
  }
}
