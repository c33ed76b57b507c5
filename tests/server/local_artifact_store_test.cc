#include "server/local_artifact_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "server/sha256.h"

namespace xrl::server {
namespace {

namespace fs = std::filesystem;

class LocalArtifactStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("xrl-artifacts-test-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  const std::string id_ = "j00000000000000a1";
};

TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(LocalArtifactStoreTest, WritesADigestAndReadsBack) {
  const LocalArtifactStore store(dir_.string());
  std::string big(3 << 20, 'x');
  big[12345] = 'y';
  ASSERT_TRUE(store.Write(id_, big).ok());
  EXPECT_TRUE(fs::exists(dir_ / (id_ + ".sha256")));
  EXPECT_EQ(*store.ReadBytes(id_), big);
  EXPECT_EQ(*store.ReadRange(id_, 0, 10), big.substr(0, 10));
  EXPECT_EQ(*Sha256HexOfFile((dir_ / (id_ + ".json")).string()), Sha256Hex(big));
  EXPECT_TRUE(store.Verify(id_).ok());
  ASSERT_TRUE(store.Remove(id_).ok());
  EXPECT_FALSE(fs::exists(dir_ / (id_ + ".sha256")));
  EXPECT_EQ(store.ReadBytes(id_).status().code(), absl::StatusCode::kNotFound);
}

// Issue 15: a truncated teacher was served and downloaded with exit 0.
TEST_F(LocalArtifactStoreTest, ATruncatedOrAlteredArtifactIsDataLossNamingTheJob) {
  const LocalArtifactStore store(dir_.string());
  ASSERT_TRUE(store.Write(id_, R"({"format":"xrl.ppo_teacher","weights":[1,2,3]})").ok());
  const fs::path file = dir_ / (id_ + ".json");
  fs::resize_file(file, 20);
  for (const absl::Status& s :
       {store.ReadBytes(id_).status(), store.ReadRange(id_, 0, 1 << 20).status(), store.Verify(id_),
        store.Read(id_).status()}) {
    EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss) << s;
    EXPECT_NE(s.message().find("artifact of job '" + id_ + "' is damaged"), std::string::npos) << s;
    // Issue 25 item 9: the client is told the job, not the server's file path (that is logged).
    EXPECT_EQ(s.message().find(dir_.string()), std::string::npos) << s;
    EXPECT_EQ(s.message().find(".json"), std::string::npos) << s;
  }
  // Same size, one byte changed.
  ASSERT_TRUE(store.Write(id_, "0123456789").ok());
  std::ofstream(file, std::ios::binary | std::ios::in | std::ios::out).put('X');
  EXPECT_EQ(store.ReadBytes(id_).status().code(), absl::StatusCode::kDataLoss);
  // Later ranges of a download are not re-hashed (the first one was).
  EXPECT_TRUE(store.ReadRange(id_, 5, 5).ok());
}

TEST_F(LocalArtifactStoreTest, AnArtifactFromBeforeDigestsIsReadUnchecked) {
  const LocalArtifactStore store(dir_.string());
  std::ofstream(dir_ / (id_ + ".json")) << "{}";
  EXPECT_EQ(*store.ReadBytes(id_), "{}");
  EXPECT_TRUE(store.Verify(id_).ok());
}

}  // namespace
}  // namespace xrl::server
