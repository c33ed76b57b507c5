#include "server/scratch_dir.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace xrl::server {
namespace {

namespace fs = std::filesystem;

// Issue 15: a SIGKILL during report building left its scratch directory forever.
TEST(ScratchDir, RemovesWhatDeadProcessesLeftAndKeepsLiveOnes) {
  const fs::path parent =
      fs::temp_directory_path() / ("xrl-scratch-test-" + std::to_string(getpid()));
  fs::remove_all(parent);
  fs::create_directories(parent / "run-2147483646" / "report-j1");  // no such process
  std::ofstream(parent / "run-2147483646" / "report-j1" / "page.html") << "x";
  fs::create_directories(parent / "j0123456789abcdef");  // the layout before run-<pid>
  const std::string live = "run-" + std::to_string(getppid());
  fs::create_directories(parent / live);

  absl::StatusOr<std::string> dir = MakeScratchDir(parent.string());
  ASSERT_TRUE(dir.ok()) << dir.status();
  EXPECT_EQ(*dir, (parent / ("run-" + std::to_string(getpid()))).string());
  EXPECT_TRUE(fs::is_directory(*dir));
  EXPECT_FALSE(fs::exists(parent / "run-2147483646"));
  EXPECT_FALSE(fs::exists(parent / "j0123456789abcdef"));
  EXPECT_TRUE(fs::exists(parent / live));
  struct stat st {};
  ASSERT_EQ(stat(dir->c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);

  // A second start of the same process id finds its own old directory stale and starts empty.
  std::ofstream(fs::path(*dir) / "left") << "x";
  ASSERT_TRUE(MakeScratchDir(parent.string()).ok());
  EXPECT_FALSE(fs::exists(fs::path(*dir) / "left"));
  fs::remove_all(parent);
}

}  // namespace
}  // namespace xrl::server
