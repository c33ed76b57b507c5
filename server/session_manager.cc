#include "server/session_manager.h"

#include <random>

#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

constexpr int kIdLength = 32;

std::string NewId() {
  // Ids only need to be unguessable and unique, not reproducible.
  static thread_local std::mt19937_64 gen{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(kIdLength, '0');
  for (int i = 0; i < kIdLength; i += 16) {
    uint64_t bits = gen();
    for (int j = 0; j < 16; ++j, bits >>= 4) id[i + j] = kHex[bits & 15];
  }
  return id;
}

}  // namespace

absl::Status SessionManagerOptions::Validate() const {
  if (max_sessions < 1 || max_sessions > 1000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_sessions = ", max_sessions, " is out of range: allowed 1..1000000"));
  }
  if (idle_timeout.count() < 1) {
    return absl::InvalidArgumentError(absl::StrCat("session idle timeout = ", idle_timeout.count(),
                                                   " s is out of range: allowed >= 1 s"));
  }
  return absl::OkStatus();
}

SessionManager::SessionManager(SessionManagerOptions options, Clock clock)
    : options_(options),
      clock_(clock ? std::move(clock) : Clock([] { return std::chrono::steady_clock::now(); })) {}

absl::StatusOr<std::string> SessionManager::Create(std::unique_ptr<envs::Env> env) {
  auto session = std::make_shared<Session>();
  session->env = std::move(env);
  std::lock_guard<std::mutex> lock(mu_);
  const auto now = clock_();
  SweepExpiredLocked(now);
  if (static_cast<int>(sessions_.size()) >= options_.max_sessions) {
    return absl::ResourceExhaustedError(absl::StrCat("too many open sessions (limit ",
                                                     options_.max_sessions,
                                                     "); close sessions you no longer use"));
  }
  session->last_used = now;
  std::string id = NewId();
  while (sessions_.contains(id)) id = NewId();
  sessions_.emplace(id, std::move(session));
  return id;
}

absl::Status SessionManager::WithSession(const std::string& id,
                                         const std::function<absl::Status(envs::Env&)>& fn) {
  if (absl::Status s = ValidateId(id); !s.ok()) return s;
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto now = clock_();
    auto it = sessions_.find(id);
    if (it != sessions_.end() && now - it->second->last_used > options_.idle_timeout) {
      sessions_.erase(it);
      it = sessions_.end();
    }
    if (it == sessions_.end()) {
      return absl::NotFoundError(
          absl::StrCat("session_id '", id, "' not found (closed or expired)"));
    }
    it->second->last_used = now;
    session = it->second;
  }
  std::lock_guard<std::mutex> session_lock(session->mu);
  return fn(*session->env);
}

absl::Status SessionManager::Close(const std::string& id) {
  if (absl::Status s = ValidateId(id); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  if (sessions_.erase(id) == 0) {
    return absl::NotFoundError(absl::StrCat("session_id '", id, "' not found (closed or expired)"));
  }
  return absl::OkStatus();
}

int SessionManager::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(sessions_.size());
}

absl::Status SessionManager::ValidateId(const std::string& id) {
  bool ok = id.size() == kIdLength;
  for (char c : id) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError("session_id must be 32 lowercase hexadecimal characters");
}

void SessionManager::SweepExpiredLocked(std::chrono::steady_clock::time_point now) {
  std::erase_if(sessions_, [&](const auto& entry) {
    return now - entry.second->last_used > options_.idle_timeout;
  });
}

}  // namespace xrl::server
