#include "server/job_store.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/testdata_path.h"

namespace xrl::server {
namespace {

JobRecord Job(const std::string& id, int64_t sequence, JobState state) {
  JobRecord job;
  job.id = id;
  job.kind = "train";
  job.spec = {{"env_id", "CartPole-v1"}, {"seed", 3}};
  job.state = state;
  job.sequence = sequence;
  job.metrics = {{"timesteps", 256}};
  return job;
}

class SqliteJobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_job_store_");
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path() const { return (dir_ / "jobs.db").string(); }

  std::filesystem::path dir_;
};

TEST_F(SqliteJobStoreTest, PutGetListDeleteAndReopen) {
  {
    auto store = SqliteJobStore::Open(Path());
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->Put(Job("j00000000000000b2", 2, JobState::kQueued)).ok());
    ASSERT_TRUE((*store)->Put(Job("j00000000000000a1", 1, JobState::kRunning)).ok());
    JobRecord done = Job("j00000000000000b2", 2, JobState::kSucceeded);
    done.result = {{"mean_return", 500.0}};
    ASSERT_TRUE((*store)->Put(done).ok());  // replaces
    const auto list = (*store)->List();
    ASSERT_EQ(list->size(), 2u);
    EXPECT_EQ((*list)[0].id, "j00000000000000a1");  // submission order
  }
  auto store = SqliteJobStore::Open(Path());  // survives a reopen
  ASSERT_TRUE(store.ok());
  const auto job = (*store)->Get("j00000000000000b2");
  ASSERT_TRUE(job.ok());
  EXPECT_EQ(job->state, JobState::kSucceeded);
  EXPECT_EQ(job->result["mean_return"], 500.0);
  EXPECT_EQ(job->spec["seed"], 3);
  EXPECT_TRUE((*store)->Delete("j00000000000000a1").ok());
  EXPECT_EQ((*store)->Delete("j00000000000000a1").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ((*store)->Get("j00000000000000a1").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SqliteJobStoreTest, UnopenablePathIsAnError) {
  auto store = SqliteJobStore::Open((dir_ / "missing" / "dir" / "jobs.db").string());
  EXPECT_FALSE(store.ok());
  EXPECT_NE(store.status().message().find("cannot open job database"), std::string::npos);
}

TEST(JobRecordTest, JsonRoundTripAndIdRules) {
  JobRecord job = Job("j0123456789abcdef", 7, JobState::kFailed);
  job.error = "boom";
  auto back = JobFromJson(nlohmann::json::parse(ToJson(job).dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ToJson(*back), ToJson(job));
  EXPECT_TRUE(ToJson(job)["done"].get<bool>());
  EXPECT_FALSE(ValidateJobId("j0123456789ABCDEF").ok());
  EXPECT_FALSE(ValidateJobId("../j0123456789abc").ok());
  EXPECT_FALSE(ValidateJobId("").ok());
}

}  // namespace
}  // namespace xrl::server
