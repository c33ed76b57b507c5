#include "server/scratch_dir.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace xrl::server {
namespace {

namespace fs = std::filesystem;

// True unless `name` is run-<pid> of a process that exists (kill(pid, 0) does not fail with
// ESRCH; EPERM means it exists under another user).
bool Stale(const std::string& name) {
  if (!absl::StartsWith(name, "run-")) return true;
  int pid = 0;
  if (!absl::SimpleAtoi(name.substr(4), &pid) || pid <= 0) return true;
  if (pid == getpid()) return true;
  return kill(pid, 0) != 0 && errno == ESRCH;
}

}  // namespace

absl::StatusOr<std::string> MakeScratchDir(const std::string& parent) {
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create '", parent, "': ", ec.message()));
  int removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(parent, ec)) {
    if (!Stale(e.path().filename().string())) continue;
    std::error_code rm;
    fs::remove_all(e.path(), rm);
    if (rm) {
      spdlog::warn("cannot remove stale scratch '{}': {}", e.path().string(), rm.message());
    } else {
      ++removed;
    }
  }
  if (ec) return absl::InternalError(absl::StrCat("cannot list '", parent, "': ", ec.message()));
  if (removed > 0) spdlog::info("removed {} stale scratch entries from '{}'", removed, parent);
  const std::string dir = absl::StrCat(parent, "/run-", getpid());
  fs::create_directory(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create '", dir, "': ", ec.message()));
  fs::permissions(dir, fs::perms::owner_all, ec);
  return dir;
}

}  // namespace xrl::server
