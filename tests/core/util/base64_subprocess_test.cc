#include <gtest/gtest.h>

#include <filesystem>

#include "core/util/base64.h"
#include "core/util/file_io.h"
#include "core/util/subprocess.h"
#include "tests/testdata_path.h"

namespace xrl::util {
namespace {

TEST(Base64Test, MatchesRfc4648VectorsAndRoundTripsBinary) {
  // RFC 4648 section 10.
  const std::vector<std::pair<std::string, std::string>> vectors = {{"", ""},
                                                                    {"f", "Zg=="},
                                                                    {"fo", "Zm8="},
                                                                    {"foo", "Zm9v"},
                                                                    {"foob", "Zm9vYg=="},
                                                                    {"fooba", "Zm9vYmE="},
                                                                    {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    EXPECT_EQ(Base64Encode(plain), encoded);
    EXPECT_EQ(*Base64Decode(encoded), plain);
  }
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  EXPECT_EQ(*Base64Decode(Base64Encode(bytes)), bytes);
}

TEST(Base64Test, RejectsMalformedText) {
  EXPECT_EQ(Base64Decode("abc").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Base64Decode("ab!d").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Base64Decode("a=bc").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Base64Decode("Zg==Zg==").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RunProgramTest, ReportsExitStatusOutputAndMissingPrograms) {
  const std::filesystem::path dir = xrl::testing::MakeTempDir("xrl-subprocess-");
  const std::string log = (dir / "log").string();
  EXPECT_TRUE(RunProgram({"sh", "-c", "echo hello > out.txt"}, dir.string(), log).ok());
  EXPECT_EQ(*ReadFile((dir / "out.txt").string()), "hello\n");

  const absl::Status failed = RunProgram({"sh", "-c", "echo broken >&2; exit 3"}, "", log);
  EXPECT_EQ(failed.code(), absl::StatusCode::kInternal);
  EXPECT_NE(failed.message().find("exit status 3"), std::string::npos) << failed;
  EXPECT_NE(failed.message().find("broken"), std::string::npos) << failed;

  const absl::Status missing = RunProgram({"xrl-no-such-program"}, "", log);
  EXPECT_EQ(missing.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(missing.message().find("xrl-no-such-program"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace xrl::util
