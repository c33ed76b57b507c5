#include "server/data_dir_lock.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace xrl::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Issue 25 item 8: a second xrld on the same data dir started and took over the first one's
// running job. The lock refuses it, naming the holder's pid; a holder's end frees the dir.
TEST(DataDirLockTest, ASecondHolderIsRefusedNamingTheFirstsPid) {
  const fs::path dir = FreshDir("xrl-lock-test");
  {
    absl::StatusOr<DataDirLock> first = DataDirLock::Acquire(dir.string());
    ASSERT_TRUE(first.ok()) << first.status();
    absl::StatusOr<DataDirLock> second = DataDirLock::Acquire(dir.string());
    EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_THAT(second.status().message(),
                HasSubstr("is in use by another xrld (pid " + std::to_string(getpid()) + ","));
    EXPECT_THAT(second.status().message(), HasSubstr(dir.string()));
    DataDirLock moved = *std::move(first);  // a moved lock is still held
    EXPECT_FALSE(DataDirLock::Acquire(dir.string()).ok());
  }
  EXPECT_TRUE(DataDirLock::Acquire(dir.string()).ok());
  fs::remove_all(dir);
}

// The kernel frees the lock of a process killed with SIGKILL: the stale file (with the dead
// pid in it) does not block the restart.
TEST(DataDirLockTest, AKilledHoldersLockIsFreeAgain) {
  const fs::path dir = FreshDir("xrl-lock-kill-test");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    absl::StatusOr<DataDirLock> held = DataDirLock::Acquire(dir.string());
    const char ok = held.ok() ? '1' : '0';
    (void)!write(ready[1], &ok, 1);
    pause();  // until killed
    _exit(0);
  }
  char ok = 0;
  ASSERT_EQ(read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, '1');
  absl::StatusOr<DataDirLock> refused = DataDirLock::Acquire(dir.string());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.status().message(), HasSubstr("(pid " + std::to_string(child) + ","));
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  absl::StatusOr<DataDirLock> after = DataDirLock::Acquire(dir.string());
  EXPECT_TRUE(after.ok()) << after.status();
  std::ifstream file(dir / DataDirLock::kFileName);
  std::string pid;
  file >> pid;
  EXPECT_EQ(pid, std::to_string(getpid()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace xrl::server
