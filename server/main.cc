// xrld: the xrl gRPC server.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"
#include "server/artifact_service.h"
#include "server/artifact_store.h"
#include "server/auth.h"
#include "server/data_dir_check.h"
#include "server/data_dir_lock.h"
#include "server/environment_service.h"
#include "server/http/http_frontend.h"
#include "server/job_manager.h"
#include "server/job_service.h"
#include "server/jobs/job_kinds.h"
#include "server/local_artifact_store.h"
#include "server/metrics/rpc_metrics.h"
#include "server/pg_job_store.h"
#include "server/scratch_dir.h"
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

// xrld --check: prints each problem of the data dir (or of --store) on its own line; 0 when
// clean, 1 when a problem was found or the store cannot be read, 2 when --data-dir is not a
// directory. Changes nothing.
// Where --store points, with the password of --store-password-file (its first line), if any.
absl::StatusOr<xrl::server::PgTarget> StoreTarget(const xrl::server::ServerOptions& options) {
  xrl::server::PgTarget target;
  target.uri = options.store;
  if (!options.store_password_file.empty()) {
    absl::StatusOr<std::string> password = xrl::util::ReadFile(options.store_password_file);
    if (!password.ok()) {
      return absl::Status(password.status().code(),
                          absl::StrCat("--store-password-file: ", password.status().ToString()));
    }
    while (!password->empty() && (password->back() == '\n' || password->back() == '\r')) {
      password->pop_back();
    }
    target.password = *std::move(password);
  }
  return target;
}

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
    absl::StatusOr<xrl::server::PgTarget> target = StoreTarget(options);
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

int Run(const xrl::server::ServerOptions& options) {
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  const std::string data_dir =
      options.data_dir.empty() ? xrl::server::DefaultDataDir() : options.data_dir;
  // Models, datasets and the job database are the users' data: everything xrld creates is its
  // owner's alone (directories 0700, files 0600).
  umask(077);
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    spdlog::critical("cannot create --data-dir '{}': {}", data_dir, ec.message());
    return 1;
  }
  const auto data_perms = std::filesystem::status(data_dir, ec).permissions();
  if (!ec && (data_perms & (std::filesystem::perms::group_all |
                            std::filesystem::perms::others_all)) != std::filesystem::perms::none) {
    // An existing directory is left as the operator made it, but said loudly.
    spdlog::warn("--data-dir '{}' is accessible by other users (mode {:04o}): run chmod 700 '{}'",
                 data_dir, static_cast<unsigned>(data_perms), data_dir);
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

  // One server owns the data dir's job database: a second one would re-queue and run the first
  // one's running jobs (RequeueRunning). Held until Run returns; the kernel drops it if xrld dies.
  std::optional<xrl::server::DataDirLock> data_dir_lock;
  if (options.store.empty()) {
    absl::StatusOr<xrl::server::DataDirLock> lock = xrl::server::DataDirLock::Acquire(data_dir);
    if (!lock.ok()) {
      spdlog::critical("{}", std::string(lock.status().message()));
      return 1;
    }
    data_dir_lock.emplace(*std::move(lock));
  }

  // Jobs and their artifacts persist under the data dir; unfinished jobs re-run after a restart.
  const std::string artifact_dir = data_dir + "/artifacts";
  std::filesystem::create_directories(artifact_dir, ec);
  if (ec) {
    spdlog::critical("cannot create '{}': {}", artifact_dir, ec.message());
    return 1;
  }
  absl::StatusOr<std::string> scratch = xrl::server::MakeScratchDir(data_dir + "/scratch");
  if (!scratch.ok()) {
    spdlog::critical("{}", scratch.status().ToString());
    return 1;
  }
  const std::string scratch_dir = *scratch;
  // SQLite + artifact files in the data dir (one server), or PostgreSQL shared by replicas.
  const xrl::server::LocalArtifactStore local_artifacts(artifact_dir);
  std::unique_ptr<xrl::server::JobStore> store;
  const xrl::server::ArtifactStore* artifacts = &local_artifacts;
  if (options.store.empty()) {
    absl::StatusOr<std::unique_ptr<xrl::server::SqliteJobStore>> sqlite =
        xrl::server::SqliteJobStore::Open(data_dir + "/jobs.db", &local_artifacts);
    if (!sqlite.ok()) {
      spdlog::critical("{}", sqlite.status().ToString());
      return 1;
    }
    store = *std::move(sqlite);
  } else {
    xrl::server::PgStoreOptions pg;
    absl::StatusOr<xrl::server::PgTarget> target = StoreTarget(options);
    if (!target.ok()) {
      spdlog::critical("{}", std::string(target.status().message()));
      return 1;
    }
    pg.target = *std::move(target);
    pg.lease_ttl = std::chrono::milliseconds(options.lease_ttl_ms);
    absl::StatusOr<std::unique_ptr<xrl::server::PgJobStore>> shared =
        xrl::server::PgJobStore::Open(pg);
    if (!shared.ok()) {
      spdlog::critical("{}", shared.status().ToString());
      return 1;
    }
    artifacts = (*shared)->artifacts();
    store = *std::move(shared);
    spdlog::info("job store: {} (shared; lease TTL {} ms)", pg.target.Redacted(),
                 options.lease_ttl_ms);
  }
  xrl::server::JobKindRegistry kinds;
  const auto ttl = std::chrono::milliseconds(options.lease_ttl_ms);
  xrl::server::JobManager jobs(store.get(), &kinds,
                               {.workers = options.workers,
                                .max_queued = options.max_queued_jobs,
                                .run_jobs = options.role != "api",
                                .renew_interval = ttl / 3,
                                .reap_interval = ttl / 2,
                                .max_attempts = options.max_attempts,
                                .checkpoint_interval = std::chrono::milliseconds(
                                    std::llround(options.checkpoint_seconds * 1000.0)),
                                .admission = options.admission});
  xrl::server::jobs::RegisterJobKinds(&kinds, &jobs, artifacts, {.tmp_dir = scratch_dir});
  if (absl::Status s = jobs.Start(); !s.ok()) {
    spdlog::critical("cannot start the job manager: {}", s.ToString());
    return 1;
  }
  // Validate() has resolved the watch limits once already.
  xrl::server::JobServiceImpl job_service(&jobs, artifacts, &auth,
                                          *options.watch.Resolve(options.max_rpc_threads));
  xrl::server::ArtifactServiceImpl artifact_service(&jobs, artifacts, &auth, options.admission);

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
  grpc::ResourceQuota quota("xrld");
  quota.SetMaxThreads(options.max_rpc_threads);
  builder.SetResourceQuota(quota);
  int port = 0;
  builder.AddListeningPort(options.listen, credentials, &port);
  if (options.role != "worker") {
    builder.RegisterService(&environment_service);
    builder.RegisterService(&job_service);
    builder.RegisterService(&artifact_service);
  }
  xrl::server::metrics::RpcMetrics rpc_metrics;  // per method and code, for --http's /metrics
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(rpc_metrics.InterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    if (options.tls_cert.empty()) {
      spdlog::critical("cannot listen on '{}' (address in use or not local?)", options.listen);
    } else {
      // gRPC reports a key that does not belong to its certificate (or a file that is not PEM)
      // only as a failure to listen.
      spdlog::critical(
          "cannot listen on '{}' with TLS: check that --tls-key '{}' is the private key of "
          "--tls-cert '{}' and that both are PEM, and that the address is free",
          options.listen, options.tls_key, options.tls_cert);
    }
    return 1;
  }
  const std::string host = options.listen.substr(0, options.listen.rfind(':'));
  spdlog::info("xrld listening on {}:{} role={} data_dir={} auth={} tls={}", host, port,
               options.role, data_dir, auth.enabled() ? "bearer token" : "none",
               options.tls_cert.empty() ? "off" : "on");
  if (!options.port_file.empty() && !WritePortFile(options.port_file, port)) {
    spdlog::critical("cannot write --port-file '{}'", options.port_file);
    server->Shutdown();
    return 1;
  }

  std::unique_ptr<xrl::server::http::HttpFrontend> http;
  if (!options.http.empty()) {
    absl::StatusOr<std::unique_ptr<xrl::server::http::HttpFrontend>> started =
        xrl::server::http::HttpFrontend::Start(
            {.listen = options.http,
             .tmp_dir = scratch_dir,
             .jobs_db = options.store.empty() ? data_dir + "/jobs.db" : "",
             .artifact_dir = options.store.empty() ? artifact_dir : ""},
            &jobs, artifacts, &sessions, &auth, &rpc_metrics);
    if (!started.ok()) {
      spdlog::critical("{}", started.status().ToString());
      server->Shutdown();
      return 1;
    }
    http = *std::move(started);
    spdlog::info("HTTP (/metrics, dashboard) on {}:{}",
                 options.http.substr(0, options.http.rfind(':')), http->port());
  }

  // Health follows the store: NOT_SERVING while the database cannot be reached.
  std::mutex health_mu;
  std::condition_variable health_cv;
  bool stopping = false;
  std::thread health_thread([&] {
    bool serving = true;
    std::unique_lock<std::mutex> lock(health_mu);
    while (!stopping) {
      lock.unlock();
      const absl::Status ping = store->Ping();
      lock.lock();
      if (stopping) break;
      if (ping.ok() != serving) {
        serving = ping.ok();
        server->GetHealthCheckService()->SetServingStatus(serving);
        if (serving) {
          spdlog::info("job store reachable again: SERVING");
        } else {
          spdlog::warn("job store unreachable, NOT_SERVING: {}", ping.ToString());
        }
      }
      health_cv.wait_for(lock, std::chrono::seconds(1), [&] { return stopping; });
    }
  });
  std::thread signal_thread([&] {
    int signo = 0;
    sigwait(&signals, &signo);
    spdlog::info("received signal {}, shutting down", signo);
    {
      std::lock_guard<std::mutex> lock(health_mu);
      stopping = true;
    }
    health_cv.notify_all();
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  });
  server->Wait();
  if (http != nullptr) http->Stop();
  signal_thread.join();
  health_thread.join();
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
