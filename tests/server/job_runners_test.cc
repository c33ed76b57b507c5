// The four job kinds end to end through the job manager, on small budgets.
#include "server/job_runners.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/server/in_memory_job_store.h"
#include "tests/testdata_path.h"

namespace xrl::server {
namespace {

class JobRunnersTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_runners_");
    ASSERT_FALSE(dir_.empty());
    artifacts_ = std::make_unique<ArtifactStore>(dir_.string());
    manager_ = std::make_unique<JobManager>(&store_, MakeJobRunners(artifacts_.get()),
                                            JobManagerOptions{.workers = 2});
    ASSERT_TRUE(manager_->Start().ok());
  }
  void TearDown() override {
    manager_.reset();
    std::filesystem::remove_all(dir_);
  }

  absl::StatusOr<JobRecord> Submit(const std::string& kind, const nlohmann::json& spec) {
    absl::StatusOr<nlohmann::json> normalized =
        NormalizeSpec(kind, spec, [this](const std::string& id) { return manager_->Get(id); });
    if (!normalized.ok()) return normalized.status();
    return manager_->Submit(kind, *normalized);
  }
  JobRecord Run(const std::string& kind, const nlohmann::json& spec) {
    absl::StatusOr<JobRecord> job = Submit(kind, spec);
    EXPECT_TRUE(job.ok()) << job.status();
    JobRecord j = *job;
    while (!j.done()) j = *manager_->WaitForChange(j.id, j.version, std::chrono::seconds(5));
    EXPECT_EQ(j.state, JobState::kSucceeded) << j.error;
    return j;
  }

  std::filesystem::path dir_;
  InMemoryJobStore store_;
  std::unique_ptr<ArtifactStore> artifacts_;
  std::unique_ptr<JobManager> manager_;
};

TEST_F(JobRunnersTest, TrainCollectDistillEvaluateChain) {
  const JobRecord train =
      Run("train", {{"env_id", "CartPole-v1"}, {"timesteps", 5120}, {"seed", 1}});
  EXPECT_EQ(train.result["timesteps"], 5120);
  EXPECT_GT(train.result["curve"].size(), 10u);
  EXPECT_TRUE(std::filesystem::exists(dir_ / (train.id + ".json")));
  const JobRecord collect = Run("collect", {{"teacher", train.id}, {"steps", 600}});
  EXPECT_EQ(collect.result["rows"], 600);
  EXPECT_EQ(collect.spec["seed"], 20000);  // default filled in
  const JobRecord tree =
      Run("distill", {{"dataset", collect.id}, {"student", "tree"}, {"tree", {{"max_depth", 2}}}});
  EXPECT_LE(tree.result["n_leaves"].get<int>(), 4);
  EXPECT_EQ(tree.result["feature_importances"].size(), 4u);
  EXPECT_GT(tree.result["train_accuracy"].get<double>(), 0.6);
  EXPECT_EQ(tree.result["rules"]["format"], "xrl.tree_rules");
  const JobRecord logreg = Run("distill", {{"dataset", collect.id}, {"student", "logreg"}});
  EXPECT_EQ(logreg.result["feature_importances"].size(), 4u);
  const JobRecord eval_tree = Run("evaluate", {{"policy", tree.id}, {"episodes", 5}});
  EXPECT_EQ(eval_tree.result["returns"].size(), 5u);
  EXPECT_TRUE(eval_tree.result.contains("fidelity"));
  const JobRecord eval_teacher = Run("evaluate", {{"policy", train.id}, {"episodes", 3}});
  EXPECT_FALSE(eval_teacher.result.contains("fidelity"));
  EXPECT_EQ(eval_teacher.result["reward_threshold"], 475.0);
}

TEST_F(JobRunnersTest, SpecsAreValidatedWithFieldNames) {
  auto bad = Submit("train", {{"env_id", "Pong-v5"}});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("env_id"), std::string::npos);
  bad = Submit("train", {{"env_id", "CartPole-v1"}, {"timesteps", -5}});
  EXPECT_NE(bad.status().message().find("timesteps: must be an integer in 0..1000000000"),
            std::string::npos);
  bad = Submit("train", {{"env_id", "CartPole-v1"}, {"config", {{"gamma", 2.0}}}});
  EXPECT_NE(bad.status().message().find("gamma"), std::string::npos);
  bad = Submit("train", {{"env_id", "CartPole-v1"}, {"colour", 1}});
  EXPECT_NE(bad.status().message().find("colour: unknown field"), std::string::npos);
  bad = Submit("collect", {{"teacher", "j0000000000000000"}});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kNotFound);
  bad = Submit("collect", {{"teacher", "../../etc/passwd"}});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  bad = Submit("evaluate", {{"episodes", 5}});
  EXPECT_NE(bad.status().message().find("policy: required"), std::string::npos);

  const JobRecord train = Run("train", {{"env_id", "MountainCar-v0"}, {"timesteps", 256}});
  bad = Submit("distill", {{"dataset", train.id}, {"student", "tree"}});
  EXPECT_NE(bad.status().message().find("a collect or upload job is needed"), std::string::npos);
  // A reference to an unfinished job is refused.
  auto slow = Submit("train", {{"env_id", "Acrobot-v1"}, {"timesteps", 2000000}});
  ASSERT_TRUE(slow.ok());
  bad = Submit("collect", {{"teacher", slow->id}});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(manager_->Cancel(slow->id).ok());
  const JobRecord collect = Run("collect", {{"teacher", train.id}, {"steps", 100}});
  bad = Submit("distill", {{"dataset", collect.id}, {"student", "forest"}});
  EXPECT_NE(bad.status().message().find("student: must be 'tree' or 'logreg'"), std::string::npos);
  bad = Submit("distill",
               {{"dataset", collect.id}, {"student", "tree"}, {"tree", {{"max_depth", 99}}}});
  EXPECT_NE(bad.status().message().find("max_depth = 99"), std::string::npos);
}

}  // namespace
}  // namespace xrl::server

namespace xrl::server {
namespace {

TEST_F(JobRunnersTest, DaggerAndViperDistillJobs) {
  const JobRecord train =
      Run("train", {{"env_id", "CartPole-v1"}, {"timesteps", 2048}, {"seed", 2}});
  const JobRecord collect = Run("collect", {{"teacher", train.id}, {"steps", 300}});
  const JobRecord dagger = Run("distill", {{"dataset", collect.id},
                                           {"student", "tree"},
                                           {"method", "dagger"},
                                           {"tree", {{"max_depth", 2}}},
                                           {"dagger", {{"iterations", 3}, {"eval_episodes", 3}}}});
  EXPECT_EQ(dagger.spec["dagger"]["steps_per_iteration"], 300);  // the collect's
  EXPECT_EQ(dagger.spec["dagger"]["rollout_seed"], 20000);
  EXPECT_TRUE(dagger.spec["dagger"]["gamma"].is_null());  // the teacher's, at run time
  EXPECT_EQ(dagger.result["method"], "dagger");
  ASSERT_EQ(dagger.result["rounds"].size(), 3u);
  EXPECT_EQ(dagger.result["aggregated_rows"], 900);
  EXPECT_EQ(dagger.result["rounds"][2]["rows"], 900);
  EXPECT_LE(dagger.result["n_leaves"].get<int>(), 4);
  const int best = dagger.result["best_iteration"];
  EXPECT_GE(best, 0);
  EXPECT_LT(best, 3);
  const JobRecord viper = Run("distill", {{"dataset", collect.id},
                                          {"student", "tree"},
                                          {"method", "viper"},
                                          {"dagger", {{"iterations", 2}, {"eval_episodes", 2}}}});
  EXPECT_EQ(viper.spec["dagger"]["viper"], true);
  EXPECT_GT(viper.result["rounds"][1]["mean_weight"].get<double>(), 0.0);
  const JobRecord logreg = Run("distill", {{"dataset", collect.id},
                                           {"student", "logreg"},
                                           {"method", "dagger"},
                                           {"dagger", {{"iterations", 2}, {"eval_episodes", 2}}}});
  EXPECT_EQ(logreg.result["rounds"].size(), 2u);
  const JobRecord eval = Run("evaluate", {{"policy", dagger.id}, {"episodes", 3}});
  EXPECT_TRUE(eval.result.contains("fidelity"));

  auto bad = Submit("distill", {{"dataset", collect.id}, {"student", "tree"}, {"method", "magic"}});
  EXPECT_NE(bad.status().message().find("method: must be 'bc', 'dagger' or 'viper'"),
            std::string::npos);
  bad = Submit("distill",
               {{"dataset", collect.id}, {"student", "tree"}, {"dagger", {{"iterations", 2}}}});
  EXPECT_NE(bad.status().message().find("dagger: only for method dagger or viper"),
            std::string::npos);
  bad = Submit("distill", {{"dataset", collect.id},
                           {"student", "tree"},
                           {"method", "dagger"},
                           {"dagger", {{"iterations", 0}}}});
  EXPECT_NE(bad.status().message().find("dagger: iterations = 0 is out of range"),
            std::string::npos);
  bad = Submit("distill", {{"dataset", collect.id},
                           {"student", "tree"},
                           {"method", "dagger"},
                           {"dagger", {{"viper", true}}}});
  EXPECT_NE(bad.status().message().find("set by method"), std::string::npos);
}

}  // namespace
}  // namespace xrl::server
