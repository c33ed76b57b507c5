#include "server/server_options.h"

#include <cstdlib>

#include "absl/strings/str_cat.h"

namespace xrl::server {

absl::Status ServerOptions::Validate() const {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--listen '", listen, "' must be HOST:PORT (port 0..65535)"));
  }
  const std::string port = listen.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--listen port '", port, "' is out of range: allowed 0..65535"));
  }
  static constexpr const char* kLevels[] = {"trace", "debug",    "info", "warn",
                                            "error", "critical", "off"};
  bool level_ok = false;
  for (const char* l : kLevels) level_ok = level_ok || log_level == l;
  if (!level_ok) {
    return absl::InvalidArgumentError(
        absl::StrCat("--log-level '", log_level,
                     "' is not one of trace, debug, info, warn, error, critical, off"));
  }
  if (role != "all" && role != "api" && role != "worker") {
    return absl::InvalidArgumentError(
        absl::StrCat("--role '", role, "' is not one of all, api, worker"));
  }
  if (!store.empty() && store.rfind("postgresql://", 0) != 0 &&
      store.rfind("postgres://", 0) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--store must be a postgresql:// URI (or absent for SQLite in --data-dir); got '",
        store.substr(0, store.find(':')), ":...'"));
  }
  if (store.empty() && role != "all") {
    return absl::InvalidArgumentError(
        absl::StrCat("--role ", role,
                     " needs a shared --store postgresql://...; a SQLite "
                     "store belongs to one server running every role"));
  }
  if (store.find('@') != std::string::npos &&
      store.find(':', store.find("://") + 3) < store.find('@')) {
    return absl::InvalidArgumentError(
        "--store: put the password in --store-password-file or PGPASSFILE, not in the URI "
        "(command lines are visible to every user of the machine)");
  }
  if (lease_ttl_ms < 100 || lease_ttl_ms > 3600000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--lease-ttl-ms ", lease_ttl_ms, " is out of range: allowed 100..3600000"));
  }
  if (!(checkpoint_seconds >= 0.0 && checkpoint_seconds <= 86400.0)) {
    return absl::InvalidArgumentError(absl::StrCat("--checkpoint-seconds ", checkpoint_seconds,
                                                   " is out of range: allowed 0..86400"));
  }
  if (max_attempts < 1 || max_attempts > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-attempts ", max_attempts, " is out of range: allowed 1..100"));
  }
  if (env_call_timeout_ms < 100 || env_call_timeout_ms > 600000) {
    return absl::InvalidArgumentError(absl::StrCat("--env-call-timeout ", env_call_timeout_ms,
                                                   " is out of range: allowed 100..600000 ms"));
  }
  for (const std::string& target : allowed_env_targets) {
    const size_t sep = target.rfind(':');
    if (target.empty() || sep == std::string::npos || sep == 0 || sep + 1 == target.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--allow-env-target '", target, "' is not HOST:PORT"));
    }
  }
  if (max_rpc_threads < 16 || max_rpc_threads > 4096) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-rpc-threads ", max_rpc_threads, " is out of range: allowed 16..4096"));
  }
  if (absl::StatusOr<WatchLimits> w = watch.Resolve(max_rpc_threads); !w.ok()) return w.status();
  if (tls_cert.empty() != tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key must be given together");
  }
  if (!http_port_file.empty() && http.empty()) {
    return absl::InvalidArgumentError("--http-port-file needs --http HOST:PORT");
  }
  if (absl::Status s = admission.Validate(); !s.ok()) return s;
  return sessions.Validate();
}

std::string DefaultDataDir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg != nullptr && *xdg != '\0') {
    return absl::StrCat(xdg, "/xrl");
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return absl::StrCat(home, "/.local/share/xrl");
  }
  return "xrl-data";
}

}  // namespace xrl::server
