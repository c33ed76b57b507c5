// The pipeline job through the job manager, with the real runners on tiny budgets.
#include "server/pipeline_runner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "core/util/base64.h"
#include "server/job_runners.h"
#include "tests/server/in_memory_job_store.h"
#include "tests/testdata_path.h"

namespace xrl::server {
namespace {

using std::chrono::milliseconds;

const nlohmann::json kTinyPipeline = {{"env_ids", {"CartPole-v1"}},
                                      {"timesteps", 2048},
                                      {"steps", 400},
                                      {"episodes", 3},
                                      {"depths", {1, 2}}};

TEST(PipelineSpecTest, FillsDefaultsAndNamesTheBadField) {
  absl::StatusOr<nlohmann::json> spec = NormalizePipelineSpec({{"env_ids", {"Acrobot-v1"}}});
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ((*spec)["depths"], nlohmann::json({1, 2, 3, 4}));
  EXPECT_EQ((*spec)["steps"], 10000);
  EXPECT_EQ((*spec)["episodes"], 100);
  EXPECT_EQ((*spec)["timesteps"], 0);
  EXPECT_EQ((*spec)["logreg"], true);
  EXPECT_EQ((*spec)["methods"], nlohmann::json({"bc"}));

  const std::vector<std::pair<nlohmann::json, std::string>> bad = {
      {nlohmann::json::object(), "env_ids: required"},
      {{{"env_ids", {"Pong-v5"}}}, "env_ids: "},
      {{{"env_ids", {"CartPole-v1", "CartPole-v1"}}}, "listed twice"},
      {{{"env_ids", {"CartPole-v1"}}, {"depths", {0}}},
       "depths: must be a list of distinct "
       "integers 1..20"},
      {{{"env_ids", {"CartPole-v1"}}, {"depths", {2, 2}}}, "depths:"},
      {{{"env_ids", {"CartPole-v1"}}, {"episodes", 0}},
       "episodes: must be an integer in 1..100000"},
      {{{"env_ids", {"CartPole-v1"}}, {"logreg", "yes"}}, "logreg: must be true or false"},
      {{{"env_ids", {"CartPole-v1"}}, {"depths", nlohmann::json::array()}, {"logreg", false}},
       "no student"},
      {{{"env_ids", {"CartPole-v1"}}, {"depths", nlohmann::json::array()}, {"methods", {"viper"}}},
       "no student"},
      {{{"env_ids", {"CartPole-v1"}}, {"methods", {"bc", "boosting"}}}, "methods: must be a list"},
      {{{"env_ids", {"CartPole-v1"}}, {"methods", nlohmann::json::array()}}, "methods: must be"},
      {{{"env_ids", {"CartPole-v1"}}, {"colour", 1}}, "colour: unknown field"}};
  for (const auto& [s, message] : bad) {
    absl::StatusOr<nlohmann::json> r = NormalizePipelineSpec(s);
    ASSERT_FALSE(r.ok()) << s;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << s;
    EXPECT_NE(r.status().message().find(message), std::string::npos) << r.status();
  }
}

class PipelineRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_pipeline_");
    ASSERT_FALSE(dir_.empty());
    artifacts_ = std::make_unique<ArtifactStore>(dir_.string());
  }
  void TearDown() override {
    manager_.reset();
    std::filesystem::remove_all(dir_);
  }

  // A manager with the real runners, some of them replaced.
  void StartManager(std::map<std::string, JobRunner> overrides = {}) {
    std::map<std::string, JobRunner> runners = MakeJobRunners(artifacts_.get());
    for (auto& [kind, runner] : overrides) runners[kind] = std::move(runner);
    manager_ =
        std::make_unique<JobManager>(&store_, std::move(runners), JobManagerOptions{.workers = 2});
    manager_->AddRunner("pipeline", MakePipelineRunner(manager_.get(), artifacts_.get(),
                                                       {.tmp_dir = dir_.string()}));
    ASSERT_TRUE(manager_->Start().ok());
  }

  JobRecord SubmitPipeline(const nlohmann::json& spec) {
    absl::StatusOr<nlohmann::json> normalized = NormalizePipelineSpec(spec);
    EXPECT_TRUE(normalized.ok()) << normalized.status();
    absl::StatusOr<JobRecord> job = manager_->Submit("pipeline", *normalized);
    EXPECT_TRUE(job.ok()) << job.status();
    return *job;
  }

  JobRecord AwaitDone(const std::string& id) {
    JobRecord job = *manager_->Get(id);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!job.done() && std::chrono::steady_clock::now() < deadline) {
      job = *manager_->WaitForChange(id, job.version, milliseconds(200));
    }
    return job;
  }

  std::vector<JobRecord> Children(const std::string& parent) {
    std::vector<JobRecord> out;
    for (JobRecord& j : manager_->List()) {
      if (j.parent == parent) out.push_back(std::move(j));
    }
    return out;
  }

  std::filesystem::path dir_;
  InMemoryJobStore store_;
  std::unique_ptr<ArtifactStore> artifacts_;
  std::unique_ptr<JobManager> manager_;
};

TEST_F(PipelineRunnerTest, RunsEveryChildAndStoresTheReport) {
  StartManager();
  const JobRecord pipeline = AwaitDone(SubmitPipeline(kTinyPipeline).id);
  ASSERT_EQ(pipeline.state, JobState::kSucceeded) << pipeline.error;
  // train, collect, teacher evaluation, 3 students x (distill + evaluate).
  const std::vector<JobRecord> children = Children(pipeline.id);
  ASSERT_EQ(children.size(), 9u);
  std::map<std::string, int> kinds;
  for (const JobRecord& c : children) {
    EXPECT_EQ(c.state, JobState::kSucceeded) << c.id;
    ++kinds[c.kind];
  }
  EXPECT_EQ(kinds, (std::map<std::string, int>{
                       {"train", 1}, {"collect", 1}, {"distill", 3}, {"evaluate", 4}}));
  const nlohmann::json& results = pipeline.result["results"];
  ASSERT_EQ(results["envs"].size(), 1u);
  const nlohmann::json& agents = results["envs"][0]["agents"];
  ASSERT_EQ(agents.size(), 4u);
  EXPECT_EQ(agents[0]["name"], "teacher");
  EXPECT_EQ(agents[1]["name"], "tree-d1");
  EXPECT_EQ(agents[1]["n_leaves"], 2);
  EXPECT_EQ(agents[3]["name"], "logreg");
  for (const nlohmann::json& a : agents) {
    EXPECT_EQ(a["episodes"], 3);
    EXPECT_GE(a["mean_return"].get<double>(), 8.0);  // CartPole never ends before step 8
    EXPECT_LE(a["mean_return"].get<double>(), 500.0);
  }
  EXPECT_TRUE(agents[2]["fidelity"].is_number());
  EXPECT_TRUE(agents[0]["fidelity"].is_null());
  EXPECT_EQ(pipeline.metrics["rows"].size(), 4u);

  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(pipeline.id);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  EXPECT_EQ((*bundle)["format"], "xrl.report_bundle");
  ASSERT_EQ((*bundle)["files"][0]["path"], "index.html");
  const std::string html = *util::Base64Decode((*bundle)["files"][0]["base64"]);
  EXPECT_NE(html.find("fig-cartpole-v1-returns"), std::string::npos);
  EXPECT_EQ(pipeline.result["files"].size(), (*bundle)["files"].size());
}

TEST_F(PipelineRunnerTest, SameSeedSameResults) {
  StartManager();
  const JobRecord a = AwaitDone(SubmitPipeline(kTinyPipeline).id);
  const JobRecord b = AwaitDone(SubmitPipeline(kTinyPipeline).id);
  ASSERT_EQ(a.state, JobState::kSucceeded);
  ASSERT_EQ(b.state, JobState::kSucceeded);
  for (size_t i = 0; i < 4; ++i) {
    const nlohmann::json& x = a.result["results"]["envs"][0]["agents"][i];
    const nlohmann::json& y = b.result["results"]["envs"][0]["agents"][i];
    EXPECT_EQ(x["mean_return"], y["mean_return"]) << i;
    EXPECT_EQ(x["fidelity"], y["fidelity"]) << i;
  }
  // The trees themselves, from each report's results.json.
  auto trees = [this](const std::string& id) {
    const nlohmann::json bundle = *artifacts_->Read(id);
    for (const nlohmann::json& f : bundle["files"]) {
      if (f["path"] == "results.json") {
        return nlohmann::json::parse(*util::Base64Decode(f["base64"]))["envs"][0]["tree_rules"];
      }
    }
    return nlohmann::json();
  };
  const nlohmann::json rules = trees(a.id);
  EXPECT_EQ(rules.size(), 2u);
  EXPECT_EQ(rules, trees(b.id));
}

TEST_F(PipelineRunnerTest, AFailedChildFailsThePipelineAndNamesIt) {
  StartManager({{"evaluate", [](const JobRecord&, JobContext&) -> absl::StatusOr<nlohmann::json> {
                   return absl::InternalError("evaluation exploded");
                 }}});
  const JobRecord pipeline = AwaitDone(SubmitPipeline(kTinyPipeline).id);
  EXPECT_EQ(pipeline.state, JobState::kFailed);
  EXPECT_NE(pipeline.error.find("CartPole-v1/evaluate/"), std::string::npos) << pipeline.error;
  EXPECT_NE(pipeline.error.find("evaluation exploded"), std::string::npos) << pipeline.error;
  // Nothing is left waiting in the queue.
  for (const JobRecord& c : Children(pipeline.id)) {
    const JobRecord now = AwaitDone(c.id);
    EXPECT_TRUE(now.done()) << c.id;
  }
}

TEST_F(PipelineRunnerTest, CancellingThePipelineCancelsItsChildren) {
  std::atomic<bool> training{false};
  StartManager({{"train", [&](const JobRecord&, JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
                   training = true;
                   while (!ctx.cancel.cancelled()) std::this_thread::sleep_for(milliseconds(2));
                   return absl::CancelledError("stopped");
                 }}});
  const JobRecord pipeline =
      SubmitPipeline({{"env_ids", {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}}});
  while (!training) std::this_thread::sleep_for(milliseconds(2));
  ASSERT_TRUE(manager_->Cancel(pipeline.id).ok());
  EXPECT_EQ(AwaitDone(pipeline.id).state, JobState::kCancelled);
  const std::vector<JobRecord> children = Children(pipeline.id);
  ASSERT_EQ(children.size(), 3u);  // the three trainings
  for (const JobRecord& c : children) EXPECT_EQ(AwaitDone(c.id).state, JobState::kCancelled);
}

TEST_F(PipelineRunnerTest, AfterARestartItReusesTheChildrenItHad) {
  std::atomic<int> trainings{0};
  std::atomic<bool> hold_collect{true};
  std::map<std::string, JobRunner> real = MakeJobRunners(artifacts_.get());
  auto counting_train = [&](const JobRecord& job, JobContext& ctx) {
    ++trainings;
    return real["train"](job, ctx);
  };
  auto held_collect = [&](const JobRecord& job, JobContext& ctx) -> absl::StatusOr<nlohmann::json> {
    while (hold_collect) {
      if (ctx.cancel.cancelled()) return absl::CancelledError("stopped");
      std::this_thread::sleep_for(milliseconds(2));
    }
    return real["collect"](job, ctx);
  };
  StartManager({{"train", counting_train}, {"collect", held_collect}});
  const std::string id = SubmitPipeline(kTinyPipeline).id;
  // Wait until the teacher is trained, then stop the server mid-pipeline.
  std::string train_id;
  while (train_id.empty()) {
    for (const JobRecord& c : Children(id)) {
      if (c.kind == "train" && c.state == JobState::kSucceeded) train_id = c.id;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  manager_->Shutdown();
  manager_.reset();
  EXPECT_EQ(store_.Get(id)->state, JobState::kRunning);  // to be resumed

  hold_collect = false;
  StartManager({{"train", counting_train}, {"collect", held_collect}});
  const JobRecord pipeline = AwaitDone(id);
  ASSERT_EQ(pipeline.state, JobState::kSucceeded) << pipeline.error;
  EXPECT_EQ(trainings.load(), 1);  // the teacher was not trained again
  EXPECT_EQ(pipeline.result["results"]["envs"][0]["agents"][0]["model_job"], train_id);
  EXPECT_EQ(Children(id).size(), 9u);
}

}  // namespace
}  // namespace xrl::server
