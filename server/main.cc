// xrld: the xrl gRPC server.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/artifact_service.h"
#include "server/auth.h"
#include "server/data_dir_check.h"
#include "server/env_registrations.h"
#include "server/environment_service.h"
#include "server/http/http_frontend.h"
#include "server/job_manager.h"
#include "server/job_service.h"
#include "server/jobs/job_kinds.h"
#include "server/metrics/rpc_metrics.h"
#include "server/pg_job_store.h"
#include "server/server_options.h"
#include "server/server_stores.h"
#include "server/session_manager.h"
#include "server/store_health.h"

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

// xrld --check: prints each problem of the data dir (or of --store) on its own line; 0 when
// clean, 1 when a problem was found or the store cannot be read, 2 when --data-dir is not a
// directory. Changes nothing.
int RunCheck(const xrl::server::ServerOptions& options) {
  // The report is the output; what the stores log for a server's operator would only repeat it.
  spdlog::set_level(spdlog::level::off);
  const std::string data_dir =
      options.data_dir.empty() ? xrl::server::DefaultDataDir() : options.data_dir;
  absl::StatusOr<xrl::server::DataDirReport> report;
  std::string checked = data_dir;
  if (options.store.empty()) {
    report = xrl::server::CheckDataDir(data_dir);
  } else {
    absl::StatusOr<xrl::server::PgTarget> target = xrl::server::StoreTarget(options);
    report = target.ok() ? xrl::server::PgJobStore::CheckReadOnly(*target) : target.status();
    if (target.ok()) checked = target->Redacted();
  }
  if (!report.ok()) {
    std::cerr << "xrld: " << report.status().message() << "\n";
    return report.status().code() == absl::StatusCode::kNotFound ? 2 : 1;
  }
  for (const std::string& problem : report->problems) std::cout << problem << "\n";
  std::cerr << "xrld --check " << checked << ": " << report->jobs << " jobs, " << report->artifacts
            << " artifacts verified, " << report->problems.size() << " problem(s)\n";
  return report->problems.empty() ? 0 : 1;
}

// Models, datasets and the job database are the users' data: everything xrld creates is its
// owner's alone (umask 077: directories 0700, files 0600). An existing directory is left as the
// operator made it, but said loudly.
absl::Status PrepareDataDir(const std::string& data_dir) {
  umask(077);
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot create --data-dir '", data_dir, "': ", ec.message()));
  }
  const auto data_perms = std::filesystem::status(data_dir, ec).permissions();
  if (!ec && (data_perms & (std::filesystem::perms::group_all |
                            std::filesystem::perms::others_all)) != std::filesystem::perms::none) {
    spdlog::warn("--data-dir '{}' is accessible by other users (mode {:04o}): run chmod 700 '{}'",
                 data_dir, static_cast<unsigned>(data_perms), data_dir);
  }
  return absl::OkStatus();
}

// SIGINT/SIGTERM are taken by a dedicated thread (WaitForShutdown): blocked here, before any other
// thread starts, so every thread (gRPC's included) inherits the mask.
sigset_t BlockShutdownSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

// The token of --auth-token-file, or none (every call allowed) without it.
absl::StatusOr<xrl::server::TokenAuth> LoadAuth(const xrl::server::ServerOptions& options) {
  if (options.auth_token_file.empty()) return xrl::server::TokenAuth();
  absl::StatusOr<xrl::server::TokenAuth> loaded =
      xrl::server::TokenAuth::FromFile(options.auth_token_file);
  if (!loaded.ok()) {
    return absl::Status(loaded.status().code(),
                        absl::StrCat("--auth-token-file: ", loaded.status().ToString()));
  }
  return loaded;
}

// The job manager's options from the flags (the lease is renewed three times per TTL and reaped
// twice).
xrl::server::JobManagerOptions ManagerOptions(const xrl::server::ServerOptions& options) {
  const auto ttl = std::chrono::milliseconds(options.lease_ttl_ms);
  return {.workers = options.workers,
          .max_queued = options.max_queued_jobs,
          .run_jobs = options.role != "api",
          .renew_interval = ttl / 3,
          .reap_interval = ttl / 2,
          .max_attempts = options.max_attempts,
          .checkpoint_interval =
              std::chrono::milliseconds(std::llround(options.checkpoint_seconds * 1000.0)),
          .admission = options.admission};
}

// TLS with --tls-cert / --tls-key, plaintext without.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(
    const xrl::server::ServerOptions& options) {
  if (options.tls_cert.empty()) return grpc::InsecureServerCredentials();
  absl::StatusOr<std::string> cert = xrl::util::ReadFile(options.tls_cert);
  absl::StatusOr<std::string> key = xrl::util::ReadFile(options.tls_key);
  if (!cert.ok() || !key.ok()) {
    return absl::InvalidArgumentError("cannot read --tls-cert / --tls-key");
  }
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  return grpc::SslServerCredentials(ssl);
}

// What the gRPC server serves and how: the services (none for --role worker), the thread bound
// and the interceptors.
struct GrpcServices {
  grpc::Service* environment;
  grpc::Service* jobs;
  grpc::Service* artifacts;
  xrl::server::metrics::RpcMetrics* rpc_metrics;
};

// Builds and starts the gRPC server on --listen; `*port` is the port it got. The error's message
// says what to check.
absl::StatusOr<std::unique_ptr<grpc::Server>> StartGrpc(
    const xrl::server::ServerOptions& options, std::shared_ptr<grpc::ServerCredentials> credentials,
    const GrpcServices& services, int* port) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  grpc::ResourceQuota quota("xrld");
  quota.SetMaxThreads(options.max_rpc_threads);
  builder.SetResourceQuota(quota);
  builder.AddListeningPort(options.listen, std::move(credentials), port);
  if (options.role != "worker") {
    builder.RegisterService(services.environment);
    builder.RegisterService(services.jobs);
    builder.RegisterService(services.artifacts);
  }
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(services.rpc_metrics->InterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server != nullptr && *port != 0) return server;
  if (options.tls_cert.empty()) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on '", options.listen, "' (address in use or not local?)"));
  }
  // gRPC reports a key that does not belong to its certificate (or a file that is not PEM) only
  // as a failure to listen.
  return absl::UnavailableError(
      absl::StrCat("cannot listen on '", options.listen, "' with TLS: check that --tls-key '",
                   options.tls_key, "' is the private key of --tls-cert '", options.tls_cert,
                   "' and that both are PEM, and that the address is free"));
}

// Waits for SIGINT or SIGTERM (blocked by BlockShutdownSignals), then stops the health monitor
// and shuts the server down gracefully (5 s for calls under way).
void WaitForShutdown(const sigset_t& signals, xrl::server::StoreHealth* health,
                     grpc::Server* server) {
  int signo = 0;
  sigwait(&signals, &signo);
  spdlog::info("received signal {}, shutting down", signo);
  health->RequestStop();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
}

// Logs `status` as xrld's last word and gives Run's exit code.
int Fatal(const absl::Status& status) {
  spdlog::critical("{}", std::string(status.message()));
  return 1;
}

int Run(const xrl::server::ServerOptions& options) {
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  const std::string data_dir =
      options.data_dir.empty() ? xrl::server::DefaultDataDir() : options.data_dir;
  if (absl::Status s = PrepareDataDir(data_dir); !s.ok()) return Fatal(s);
  const sigset_t signals = BlockShutdownSignals();
  absl::StatusOr<xrl::server::TokenAuth> auth = LoadAuth(options);
  if (!auth.ok()) return Fatal(auth.status());
  xrl::server::SessionManager sessions(options.sessions);

  absl::StatusOr<xrl::server::ServerStores> stores =
      xrl::server::OpenServerStores(options, data_dir);
  if (!stores.ok()) return Fatal(stores.status());
  xrl::server::EnvRegistrations env_registrations(
      stores->jobs.get(), &xrl::envs::EnvRegistry::Global(),
      {.allowed_targets = options.allowed_env_targets,
       .call_timeout = std::chrono::milliseconds(options.env_call_timeout_ms)});
  if (absl::Status s = env_registrations.LoadAll(); !s.ok()) return Fatal(s);
  xrl::server::EnvironmentServiceImpl environment_service(&sessions, &*auth, &env_registrations);
  xrl::server::JobKindRegistry kinds;
  xrl::server::JobManager jobs(stores->jobs.get(), &kinds, ManagerOptions(options));
  xrl::server::jobs::RegisterJobKinds(&kinds, &jobs, stores->artifacts,
                                      {.tmp_dir = stores->scratch_dir});
  if (absl::Status s = jobs.Start(); !s.ok()) {
    return Fatal(absl::InternalError(absl::StrCat("cannot start the job manager: ", s.ToString())));
  }
  // Validate() has resolved the watch limits once already.
  xrl::server::JobServiceImpl job_service(&jobs, stores->artifacts, &*auth,
                                          *options.watch.Resolve(options.max_rpc_threads));
  xrl::server::ArtifactServiceImpl artifact_service(&jobs, stores->artifacts, &*auth,
                                                    options.admission);

  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials = Credentials(options);
  if (!credentials.ok()) return Fatal(credentials.status());
  xrl::server::metrics::RpcMetrics rpc_metrics;  // per method and code, for --http's /metrics
  int port = 0;
  absl::StatusOr<std::unique_ptr<grpc::Server>> server =
      StartGrpc(options, *credentials,
                {&environment_service, &job_service, &artifact_service, &rpc_metrics}, &port);
  if (!server.ok()) return Fatal(server.status());
  const std::string host = options.listen.substr(0, options.listen.rfind(':'));
  spdlog::info("xrld listening on {}:{} role={} data_dir={} auth={} tls={}", host, port,
               options.role, data_dir, auth->enabled() ? "bearer token" : "none",
               options.tls_cert.empty() ? "off" : "on");
  if (!options.port_file.empty() && !WritePortFile(options.port_file, port)) {
    (*server)->Shutdown();
    return Fatal(
        absl::InternalError(absl::StrCat("cannot write --port-file '", options.port_file, "'")));
  }

  std::unique_ptr<xrl::server::http::HttpFrontend> http;
  if (!options.http.empty()) {
    absl::StatusOr<std::unique_ptr<xrl::server::http::HttpFrontend>> started =
        xrl::server::http::HttpFrontend::Start(
            {.listen = options.http,
             .tmp_dir = stores->scratch_dir,
             .jobs_db = stores->shared() ? "" : data_dir + "/jobs.db",
             .artifact_dir = stores->shared() ? "" : stores->artifact_dir},
            &jobs, stores->artifacts, &sessions, &*auth, &rpc_metrics);
    if (!started.ok()) {
      (*server)->Shutdown();
      return Fatal(absl::Status(started.status().code(), started.status().ToString()));
    }
    http = *std::move(started);
    spdlog::info("HTTP (/metrics, dashboard) on {}:{}",
                 options.http.substr(0, options.http.rfind(':')), http->port());
    if (!options.http_port_file.empty() && !WritePortFile(options.http_port_file, http->port())) {
      http->Stop();
      (*server)->Shutdown();
      return Fatal(absl::InternalError(
          absl::StrCat("cannot write --http-port-file '", options.http_port_file, "'")));
    }
  }

  xrl::server::StoreHealth health(stores->jobs.get(), (*server)->GetHealthCheckService());
  std::thread signal_thread([&] { WaitForShutdown(signals, &health, server->get()); });
  (*server)->Wait();
  if (http != nullptr) http->Stop();
  signal_thread.join();
  health.Stop();
  jobs.Shutdown();
  spdlog::info("xrld stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  xrl::server::ServerOptions options;
  CLI::App app{"xrld: the xrl explainable-RL job server"};
  app.set_version_flag("--version", std::string("xrld ") + XRL_VERSION);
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
  app.add_option("--store", options.store,
                 "Shared job store: a libpq URI postgresql://USER@HOST:PORT/DB (also "
                 "postgresql:///DB?host=/socket/dir); default SQLite + files in --data-dir");
  app.add_option("--store-password-file", options.store_password_file,
                 "File holding the database password (else PGPASSFILE / ~/.pgpass)")
      ->check(CLI::ExistingFile);
  app.add_option("--role", options.role,
                 "all: serve RPCs and run jobs; api: RPCs only; worker: jobs only (shared store)")
      ->capture_default_str();
  app.add_option("--lease-ttl-ms", options.lease_ttl_ms,
                 "Shared store: a run's claim lapses after this long without renewal "
                 "(100..3600000)")
      ->capture_default_str();
  app.add_option("--max-attempts", options.max_attempts,
                 "Shared store: claims before a job whose server keeps dying fails (1..100)")
      ->capture_default_str();
  app.add_option("--checkpoint-seconds", options.checkpoint_seconds,
                 "Training jobs save a checkpoint at most this often and resume from it after a "
                 "crash or restart, bit for bit (0..86400 s; 0: never)")
      ->capture_default_str();
  app.add_option("--allow-env-target", options.allowed_env_targets,
                 "Environment providers (xrlctl envs add --target) xrld may dial, HOST:PORT, "
                 "comma-separated; none by default")
      ->delimiter(',');
  app.add_option("--env-call-timeout", options.env_call_timeout_ms,
                 "Deadline of each call to an environment provider, ms (100..600000); past it the "
                 "job fails with UNAVAILABLE")
      ->capture_default_str();
  app.add_option("--max-rpc-threads", options.max_rpc_threads,
                 "Bound on gRPC server threads; calls beyond it get RESOURCE_EXHAUSTED (16..4096)")
      ->capture_default_str();
  app.add_option("--max-watch-streams", options.watch.max_streams,
                 "WatchJob streams open at once (0: half of --max-rpc-threads; at most "
                 "--max-rpc-threads - 8, kept for unary calls)")
      ->capture_default_str();
  app.add_option("--max-watch-streams-per-client", options.watch.max_per_client,
                 "WatchJob streams open at once from one client address (0: a quarter of "
                 "--max-watch-streams)")
      ->capture_default_str();
  int64_t max_watch_seconds = options.watch.max_lifetime.count();
  app.add_option("--max-watch-seconds", max_watch_seconds,
                 "A WatchJob stream ends after this long; xrlctl resumes it (1..86400)")
      ->capture_default_str();
  app.add_option("--max-job-steps", options.admission.max_job_steps,
                 "Environment steps one job may take (training, collection, rollouts, "
                 "evaluation episodes at their time limit); more is RESOURCE_EXHAUSTED")
      ->capture_default_str();
  app.add_option("--max-dataset-rows", options.admission.max_dataset_rows,
                 "Rows of a dataset one job may make or aggregate")
      ->capture_default_str();
  app.add_option("--max-rollout-bytes", options.admission.max_rollout_bytes,
                 "Estimated bytes one training job holds (rollout of num_envs x n_steps, a "
                 "minibatch's activations, the networks and their optimiser state)")
      ->capture_default_str();
  app.add_option("--max-train-flops", options.admission.max_train_flops,
                 "Estimated floating-point operations of one training job (timesteps x "
                 "(2 + 6 n_epochs) x the networks' parameters)")
      ->capture_default_str();
  app.add_option("--max-upload-bytes", options.admission.max_upload_bytes,
                 "Bytes of one dataset upload or teacher import; refused once passed")
      ->capture_default_str();
  app.add_option("--max-artifact-bytes", options.admission.max_artifact_bytes,
                 "Bytes of one job's stored artifact; a job making more fails")
      ->capture_default_str();
  app.add_option("--http", options.http,
                 "Serve /metrics (Prometheus) and the dashboard on HOST:PORT (port 0: any free); "
                 "--auth-token-file protects it too, /healthz stays open");
  app.add_option("--http-port-file", options.http_port_file,
                 "Write the HTTP port chosen (with --http) to this file, as --port-file does");
  bool check = false;
  app.add_flag("--check", check,
               "Verify --data-dir (or --store) and exit, changing nothing: every job row "
               "parses, every SUCCEEDED job's artifact exists and matches its SHA-256, no orphan "
               "files, modes 0700/0600; prints each problem, exits 0 if clean, 1 if not");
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
  options.watch.max_lifetime = std::chrono::seconds(max_watch_seconds);
  if (absl::Status s = options.Validate(); !s.ok()) {
    std::cerr << "xrld: " << s.message() << "\n";
    return 2;
  }
  if (check) return RunCheck(options);
  try {
    return Run(options);
  } catch (const std::exception& e) {
    spdlog::critical("fatal: {}", e.what());
    return 1;
  }
}
