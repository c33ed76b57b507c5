#include "core/util/subprocess.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "core/util/file_io.h"

extern char** environ;

namespace xrl::util {
namespace {

// The last `max_chars` characters of the log, for error messages.
std::string LogTail(const std::string& log_path, size_t max_chars) {
  absl::StatusOr<std::string> log = ReadFile(log_path);
  if (!log.ok()) return "";
  return log->size() <= max_chars ? *log : log->substr(log->size() - max_chars);
}

}  // namespace

absl::Status RunProgram(const std::vector<std::string>& argv, const std::string& cwd,
                        const std::string& log_path) {
  if (argv.empty()) return absl::InvalidArgumentError("RunProgram: empty argv");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == ENOENT) {
    return absl::FailedPreconditionError(
        absl::StrCat("'", argv[0], "' is not installed (not found on PATH)"));
  }
  if (rc != 0) {
    return absl::InternalError(absl::StrCat("cannot start '", argv[0], "': ", std::strerror(rc)));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      return absl::InternalError(absl::StrCat("waitpid '", argv[0], "': ", std::strerror(errno)));
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return absl::FailedPreconditionError(
        absl::StrCat("'", argv[0], "' is not installed (not found on PATH)"));
  }
  return absl::InternalError(absl::StrCat("'", argv[0], "' failed (",
                                          WIFEXITED(status)
                                              ? absl::StrCat("exit status ", WEXITSTATUS(status))
                                              : absl::StrCat("signal ", WTERMSIG(status)),
                                          "): ", LogTail(log_path, 600)));
}

}  // namespace xrl::util
