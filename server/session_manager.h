// Bounded, expiring set of environment sessions shared by the environment service's handlers.
#ifndef XRL_SERVER_SESSION_MANAGER_H_
#define XRL_SERVER_SESSION_MANAGER_H_

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/envs/env.h"

namespace xrl::server {

struct SessionManagerOptions {
  // Open sessions at most; Create beyond it fails with RESOURCE_EXHAUSTED. Range 1..1000000.
  int max_sessions = 1024;
  // A session unused for longer than this is closed. Range: at least 1 s.
  std::chrono::seconds idle_timeout{600};

  absl::Status Validate() const;
};

// Thread-safe. Handlers may run concurrently on different sessions; calls on one session are
// serialised by that session's mutex.
class SessionManager {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;

  // `clock` defaults to std::chrono::steady_clock::now (tests pass a fake).
  explicit SessionManager(SessionManagerOptions options, Clock clock = nullptr);

  // Stores `env` under a new opaque id (32 lowercase hex characters). Expired sessions are swept
  // first; RESOURCE_EXHAUSTED if max_sessions are still open.
  absl::StatusOr<std::string> Create(std::unique_ptr<envs::Env> env);

  // Runs `fn` with exclusive access to the session's environment and marks it used. NOT_FOUND if
  // the id is unknown or expired, INVALID_ARGUMENT if it is malformed; else returns fn's status.
  absl::Status WithSession(const std::string& id,
                           const std::function<absl::Status(envs::Env&)>& fn);

  // Closes a session. NOT_FOUND / INVALID_ARGUMENT as for WithSession.
  absl::Status Close(const std::string& id);

  // Sessions currently stored (expired ones count until swept).
  int size() const;

 private:
  struct Session {
    std::mutex mu;
    std::unique_ptr<envs::Env> env;                   // guarded by mu
    std::chrono::steady_clock::time_point last_used;  // guarded by SessionManager::mu_
  };

  static absl::Status ValidateId(const std::string& id);
  void SweepExpiredLocked(std::chrono::steady_clock::time_point now);

  const SessionManagerOptions options_;
  const Clock clock_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;  // guarded by mu_
};

}  // namespace xrl::server

#endif  // XRL_SERVER_SESSION_MANAGER_H_
