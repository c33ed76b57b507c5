#include "core/rl/ppo_trainer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <thread>

#include "core/eval/evaluate.h"
#include "core/util/file_io.h"
#include "tests/testdata_path.h"

namespace xrl::rl {
namespace {

PpoConfig SmallCartPole(uint64_t seed) {
  PpoConfig c = *PpoPreset("CartPole-v1");
  c.total_timesteps = 25600;  // 100 rollouts of 8 x 32
  c.seed = seed;
  return c;
}

// A fixed-seed smoke run: the recent mean training return rises well above a random policy's
// (~22) and the greedy teacher balances far longer than random.
TEST(PpoTrainerTest, CartPoleReturnClearlyImproves) {
  auto result = TrainPpo(SmallCartPole(0));
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_FALSE(result->curve.empty());
  const TrainProgress& first = result->curve[4];
  const TrainProgress& last = result->curve.back();
  EXPECT_EQ(last.timesteps, 25600);
  EXPECT_LT(first.mean_return, 40.0);
  EXPECT_GT(last.mean_return, 100.0);
  auto eval = eval::Evaluate(result->teacher, {20, 10000});
  ASSERT_TRUE(eval.ok());
  EXPECT_GT(eval->mean, 150.0);
}

TEST(PpoTrainerTest, SameSeedSameModelBitForBit) {
  PpoConfig c = SmallCartPole(3);
  c.total_timesteps = 2560;
  auto a = TrainPpo(c);
  auto b = TrainPpo(c);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->teacher.Equal(b->teacher));
  EXPECT_EQ(a->teacher.ToJson().dump(), b->teacher.ToJson().dump());
  c.seed = 4;
  auto other = TrainPpo(c);
  EXPECT_FALSE(other->teacher.Equal(a->teacher));
}

TEST(PpoTrainerTest, TwoThreadsGiveTheSameModelAsOne) {
  PpoConfig c = SmallCartPole(5);
  c.total_timesteps = 2560;
  auto one = TrainPpo(c);
  c.threads = 2;
  auto two = TrainPpo(c);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_TRUE(one->teacher.Equal(two->teacher));
  c.threads = 3;
  EXPECT_NE(c.Validate().message().find("threads"), std::string::npos);
}

TEST(PpoTrainerTest, NormalisedPresetIsDeterministicToo) {
  PpoConfig c = *PpoPreset("MountainCar-v0");
  c.total_timesteps = 2048;
  auto a = TrainPpo(c);
  auto b = TrainPpo(c);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->teacher.normalizer().has_value());
  EXPECT_TRUE(a->teacher.Equal(b->teacher));
}

TEST(PpoTrainerTest, ReportsTheRewardScaleItsCriticLearntUnder) {
  PpoConfig c = *PpoPreset("Acrobot-v1");  // normalises rewards
  ASSERT_TRUE(c.normalize_reward);
  c.total_timesteps = 4096;
  c.eval_interval = 0;
  auto trained = TrainPpo(c);
  ASSERT_TRUE(trained.ok()) << trained.status();
  const PpoTeacher& t = trained->teacher;
  // Rewards of -1 per step give discounted returns of tens: the scale is well below 1.
  EXPECT_GT(t.reward_scale(), 0.0);
  EXPECT_LT(t.reward_scale(), 0.5);
  std::vector<float> obs(6, 0.0f);
  obs[0] = obs[2] = 1.0f;
  EXPECT_DOUBLE_EQ(*t.StateValue(obs), t.Value(obs) / t.reward_scale());
  absl::StatusOr<PpoTeacher> back = PpoTeacher::FromJson(nlohmann::json::parse(t.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->reward_scale(), t.reward_scale());
  EXPECT_TRUE(back->Equal(t));
  // Raw-reward teachers keep 1.
  PpoConfig raw = *PpoPreset("CartPole-v1");
  raw.total_timesteps = 256;
  EXPECT_EQ(TrainPpo(raw)->teacher.reward_scale(), 1.0);
}

TEST(PpoTrainerTest, ProgressIsReportedAndCancelStops) {
  PpoConfig c = SmallCartPole(0);
  util::CancelToken cancel;
  int calls = 0;
  auto result = TrainPpo(
      c,
      [&](const TrainProgress& p) {
        ++calls;
        EXPECT_EQ(p.iteration, calls);
        EXPECT_GT(p.steps_per_second, 0.0);
        if (calls == 3) cancel.Cancel();
      },
      &cancel);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls, 3);
}

// Runs TrainPpo(config) on a thread of its own, sets its cancel token `after` in, and returns how
// long the run took to end after that (nullopt if it had not ended `limit` later: the thread is
// then left behind, detached, so that the test fails instead of hanging). `status` gets the run's.
std::optional<std::chrono::milliseconds> CancelLatency(const PpoConfig& config,
                                                       std::chrono::milliseconds after,
                                                       std::chrono::milliseconds limit,
                                                       absl::StatusCode* status) {
  auto cancel = std::make_shared<util::CancelToken>();
  auto done = std::make_shared<std::promise<absl::StatusCode>>();
  std::future<absl::StatusCode> ended = done->get_future();
  std::thread([config, cancel, done] {
    done->set_value(TrainPpo(config, nullptr, cancel.get()).status().code());
  }).detach();
  std::this_thread::sleep_for(after);
  const auto t0 = std::chrono::steady_clock::now();
  cancel->Cancel();
  if (ended.wait_for(limit) != std::future_status::ready) return std::nullopt;
  *status = ended.get();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                               t0);
}

// Issue 25 item 4: cancel was checked only between iterations (45 s with hidden [1024]*3). One
// huge rollout, then one huge update: each is stopped within a step or a minibatch (well within
// 5 s even on a loaded machine; the iterations themselves take minutes).
TEST(PpoTrainerTest, ACancelStopsARunInsideItsRolloutAndInsideItsEpochs) {
  PpoConfig rollout_heavy = SmallCartPole(0);
  rollout_heavy.num_envs = 64;
  rollout_heavy.n_steps = 100000;  // 6.4M steps before the first update
  rollout_heavy.total_timesteps = rollout_heavy.num_envs * rollout_heavy.n_steps;
  absl::StatusCode code = absl::StatusCode::kOk;
  std::optional<std::chrono::milliseconds> latency =
      CancelLatency(rollout_heavy, std::chrono::milliseconds(300), std::chrono::seconds(20), &code);
  ASSERT_TRUE(latency.has_value()) << "a cancel during the rollout was not seen within 20 s";
  EXPECT_EQ(code, absl::StatusCode::kCancelled);
  EXPECT_LT(*latency, std::chrono::milliseconds(10000));  // loaded or sanitized; before: minutes

  PpoConfig update_heavy = SmallCartPole(0);
  update_heavy.num_envs = 1;
  update_heavy.n_steps = 512;
  update_heavy.batch_size = 1;
  update_heavy.n_epochs = 1000;  // 512,000 minibatches in the first update
  update_heavy.hidden = {256, 256};
  update_heavy.total_timesteps = 512;
  latency =
      CancelLatency(update_heavy, std::chrono::milliseconds(300), std::chrono::seconds(20), &code);
  ASSERT_TRUE(latency.has_value()) << "a cancel during the update was not seen within 20 s";
  EXPECT_EQ(code, absl::StatusCode::kCancelled);
  EXPECT_LT(*latency, std::chrono::milliseconds(10000));  // loaded or sanitized; before: minutes
}

TEST(PpoTrainerTest, CheckpointSelectionReturnsTheBestEvaluatedSnapshot) {
  PpoConfig c = SmallCartPole(0);
  c.eval_interval = 5120;
  c.eval_episodes = 5;
  auto result = TrainPpo(c);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->checkpoints.size(), 5u);  // at 5120, 10240, ..., 25600
  double best = -1;
  int64_t best_at = 0;
  for (const CheckpointEval& e : result->checkpoints) {
    if (e.mean_return >= best) {
      best = e.mean_return;
      best_at = e.timesteps;
    }
  }
  EXPECT_EQ(result->selected_timesteps, best_at);
  auto again = eval::Evaluate(result->teacher, {5, c.eval_seed});
  EXPECT_EQ(again->mean, best);
}

TEST(PpoTrainerTest, RejectsInvalidConfig) {
  PpoConfig c = SmallCartPole(0);
  c.n_epochs = 0;
  EXPECT_EQ(TrainPpo(c).status().code(), absl::StatusCode::kInvalidArgument);
}

class PpoTeacherFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_teacher_test_");
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

TEST_F(PpoTeacherFileTest, SaveLoadRoundTripIsExact) {
  PpoConfig c = *PpoPreset("Acrobot-v1");
  c.total_timesteps = 4096;
  c.n_steps = 16;
  auto trained = TrainPpo(c);
  ASSERT_TRUE(trained.ok());
  ASSERT_TRUE(trained->teacher.Save(Path("t.json")).ok());
  auto loaded = PpoTeacher::Load(Path("t.json"), "Acrobot-v1");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE(loaded->Equal(trained->teacher));
  const std::vector<float> obs = {1.0f, 0.0f, 0.9f, 0.1f, 0.3f, -0.2f};
  EXPECT_EQ(loaded->Act(obs), trained->teacher.Act(obs));
  EXPECT_EQ(loaded->Value(obs), trained->teacher.Value(obs));
}

TEST_F(PpoTeacherFileTest, WrongVersionOrEnvironmentIsAClearError) {
  PpoConfig c = SmallCartPole(0);
  c.total_timesteps = 256;
  auto trained = TrainPpo(c);
  ASSERT_TRUE(trained.ok());
  ASSERT_TRUE(trained->teacher.Save(Path("t.json")).ok());
  auto wrong_env = PpoTeacher::Load(Path("t.json"), "MountainCar-v0");
  EXPECT_EQ(wrong_env.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(wrong_env.status().message().find("trained on CartPole-v1"), std::string::npos);

  nlohmann::json j = trained->teacher.ToJson();
  j["version"] = 99;
  ASSERT_TRUE(util::WriteFileAtomically(Path("v99.json"), j.dump()).ok());
  auto wrong_version = PpoTeacher::Load(Path("v99.json"));
  EXPECT_NE(wrong_version.status().message().find("version 99"), std::string::npos);

  j = trained->teacher.ToJson();
  j["actor"]["params"].erase(0);
  EXPECT_NE(PpoTeacher::FromJson(j).status().message().find("parameters"), std::string::npos);
  ASSERT_TRUE(util::WriteFileAtomically(Path("junk.json"), "{not json").ok());
  EXPECT_FALSE(PpoTeacher::Load(Path("junk.json")).ok());
  EXPECT_EQ(PpoTeacher::Load(Path("missing.json")).status().code(), absl::StatusCode::kNotFound);
}

// ToJson -> FromJson -> ToJson gives the same bytes; a teacher with an observation normaliser.
TEST(PpoTeacherJsonTest, RoundTripGivesTheSameBytesAndConfig) {
  PpoConfig c = *PpoPreset("MountainCar-v0");
  c.total_timesteps = 256;
  c.eval_interval = 0;
  c.seed = 18446744073709551615ULL;
  absl::StatusOr<TrainResult> trained = TrainPpo(c);
  ASSERT_TRUE(trained.ok()) << trained.status();
  const PpoTeacher& t = trained->teacher;
  ASSERT_TRUE(t.normalizer().has_value());
  const std::string text = t.ToJson().dump();
  absl::StatusOr<PpoTeacher> back = PpoTeacher::FromJson(nlohmann::json::parse(text));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ToJson().dump(), text);
  EXPECT_EQ(back->config(), t.config());
  EXPECT_TRUE(back->Equal(t));
}

TEST(PpoTeacherJsonTest, ErrorsNameTheKeyAndOptionalFieldsStayOptional) {
  PpoConfig c = *PpoPreset("MountainCar-v0");
  c.total_timesteps = 256;
  c.eval_interval = 0;
  const PpoTeacher t = TrainPpo(c)->teacher;
  auto error = [](const nlohmann::json& j) {
    return std::string(PpoTeacher::FromJson(j).status().message());
  };
  // Files saved before the reward scale was recorded load with scale 1.
  nlohmann::json j = t.ToJson();
  j.erase("reward_scale");
  absl::StatusOr<PpoTeacher> old = PpoTeacher::FromJson(j);
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->reward_scale(), 1.0);
  j = t.ToJson();
  j["reward_scale"] = 0;
  EXPECT_EQ(error(j), "reward_scale: must be > 0, got 0");
  j = t.ToJson();
  j.erase("obs_normalizer");
  EXPECT_EQ(error(j), "obs_normalizer: required key is missing (null for none)");
  j = t.ToJson();
  j["obs_normalizer"]["stats"]["var"][1] = -1.0;
  EXPECT_EQ(error(j), "obs_normalizer: stats: var: entry 1 is -1: must be >= 0");
  j = t.ToJson();
  j["config"]["gamma"] = "x";
  EXPECT_EQ(error(j), "config: gamma: must be a number, got \"x\"");
  j = t.ToJson();
  j["config"]["gamma"] = 1.5;
  EXPECT_EQ(error(j), "config: gamma = 1.5 is out of range: allowed (0, 1]");
  j = t.ToJson();
  j["config"]["colour"] = "red";
  EXPECT_NE(error(j).find("config: colour: unknown key"), std::string::npos);
  j = t.ToJson();
  j.erase("config");
  EXPECT_EQ(error(j), "config: required key is missing");
  j = t.ToJson();
  j["env_id"] = "Acrobot-v1";
  EXPECT_EQ(error(j), "env_id: \"Acrobot-v1\" differs from config.env_id \"MountainCar-v0\"");
  j = t.ToJson();
  j["actor"]["sizes"][0] = 1.5;
  EXPECT_EQ(error(j), "actor.sizes[0]: must be an integer, got 1.5");
  j = t.ToJson();
  j["critic"]["params"][3] = 1e39;
  EXPECT_EQ(error(j), "critic.params[3]: must be a number within float32 range, got 1e+39");
  j = t.ToJson();
  j["actor"]["activation"] = "sigmoid";
  EXPECT_EQ(error(j), "actor.activation: must be \"tanh\" or \"relu\", got \"sigmoid\"");
  j = t.ToJson();
  j.erase("critic");
  EXPECT_EQ(error(j), "critic: required key is missing");
  j = t.ToJson();
  j["version"] = "1";  // once an exception from nlohmann's get<int>
  EXPECT_EQ(error(j), "version: must be an integer, got \"1\"");
  j["version"] = int64_t{1} << 32;  // once truncated to 0 by get<int>
  EXPECT_NE(error(j).find("unsupported PPO teacher format version 4294967296"), std::string::npos);
}

}  // namespace
}  // namespace xrl::rl
