// Resumable PPO training: a run resumed from any of its checkpoints ends with the teacher an
// uninterrupted run makes, bit for bit; unusable checkpoints are reported and ignored.
#include "core/rl/train_checkpoint.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/rl/gaussian_ppo_trainer.h"
#include "core/rl/ppo_trainer.h"

namespace xrl::rl {
namespace {

// MountainCar-v0's preset normalises observations and rewards and keeps the best of evaluated
// checkpoints, so every piece of trainer state is exercised.
PpoConfig Small(const std::string& env_id) {
  PpoConfig c = *PpoPreset(env_id);
  const int64_t per_rollout = static_cast<int64_t>(c.n_steps) * c.num_envs;
  c.total_timesteps = 8 * per_rollout;
  c.eval_interval = 3 * per_rollout;
  c.eval_episodes = 2;
  c.seed = 7;
  return c;
}

struct Saved {
  std::vector<std::string> checkpoints;
  TrainCheckpointing hooks;
};

// Hooks that save after every iteration into `saved->checkpoints`.
void SaveEveryIteration(Saved* saved) {
  saved->hooks.due = [] { return true; };
  saved->hooks.save = [saved](std::string bytes) {
    saved->checkpoints.push_back(std::move(bytes));
    return absl::OkStatus();
  };
}

template <typename Result>
void ExpectSameRun(const Result& a, const Result& b) {
  EXPECT_EQ(a.teacher.ToJson().dump(), b.teacher.ToJson().dump());
  EXPECT_EQ(a.selected_timesteps, b.selected_timesteps);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].timesteps, b.curve[i].timesteps);
    EXPECT_EQ(a.curve[i].mean_return, b.curve[i].mean_return) << "iteration " << i;
    EXPECT_EQ(a.curve[i].policy_loss, b.curve[i].policy_loss) << "iteration " << i;
  }
  ASSERT_EQ(a.checkpoints.size(), b.checkpoints.size());
  for (size_t i = 0; i < a.checkpoints.size(); ++i) {
    EXPECT_EQ(a.checkpoints[i].mean_return, b.checkpoints[i].mean_return);
  }
}

TEST(TrainCheckpointTest, ResumingFromEveryCheckpointGivesTheSameTeacherBitForBit) {
  for (const char* env : {"MountainCar-v0", "CartPole-v1"}) {
    SCOPED_TRACE(env);
    PpoConfig c = Small(env);
    if (std::string(env) == "CartPole-v1") c.threads = 2;
    const absl::StatusOr<TrainResult> plain = TrainPpo(c);
    ASSERT_TRUE(plain.ok()) << plain.status();
    Saved saved;
    SaveEveryIteration(&saved);
    const absl::StatusOr<TrainResult> saving = TrainPpo(c, nullptr, nullptr, &saved.hooks);
    ASSERT_TRUE(saving.ok()) << saving.status();
    ExpectSameRun(*plain, *saving);
    // After every iteration but the last.
    ASSERT_EQ(saved.checkpoints.size(), plain->curve.size() - 1);
    EXPECT_EQ(saving->resume.saved, static_cast<int>(saved.checkpoints.size()));
    for (size_t k = 0; k < saved.checkpoints.size(); ++k) {
      SCOPED_TRACE(k);
      TrainCheckpointing resume;
      resume.resume_from = saved.checkpoints[k];
      int reported = 0;
      const absl::StatusOr<TrainResult> resumed = TrainPpo(
          c, [&](const TrainProgress&) { ++reported; }, nullptr, &resume);
      ASSERT_TRUE(resumed.ok()) << resumed.status();
      EXPECT_TRUE(resumed->resume.resume_error.ok()) << resumed->resume.resume_error;
      EXPECT_EQ(resumed->resume.resumed_timesteps, plain->curve[k].timesteps);
      // Progress is reported for the iterations it ran, the curve holds them all.
      EXPECT_EQ(reported, static_cast<int>(plain->curve.size() - k - 1));
      ExpectSameRun(*plain, *resumed);
    }
  }
}

// The Gaussian trainer (gSDE on Pendulum-v1; normalisation and evaluated checkpoints on
// MountainCarContinuous-v0) shares the loop: the same holds.
TEST(TrainCheckpointTest, GaussianPpoResumesBitForBitToo) {
  for (const char* env : {"Pendulum-v1", "MountainCarContinuous-v0"}) {
    SCOPED_TRACE(env);
    GaussianPpoConfig c = *GaussianPpoPreset(env);
    const int64_t per_rollout = static_cast<int64_t>(c.ppo.n_steps) * c.ppo.num_envs;
    c.ppo.total_timesteps = 5 * per_rollout;
    c.ppo.eval_interval = std::string(env) == "Pendulum-v1" ? 0 : 2 * per_rollout;
    c.ppo.eval_episodes = 1;
    c.ppo.seed = 3;
    const absl::StatusOr<GaussianTrainResult> plain = TrainGaussianPpo(c);
    ASSERT_TRUE(plain.ok()) << plain.status();
    Saved saved;
    SaveEveryIteration(&saved);
    ASSERT_TRUE(TrainGaussianPpo(c, nullptr, nullptr, &saved.hooks).ok());
    ASSERT_EQ(saved.checkpoints.size(), 4u);
    for (size_t k = 0; k < saved.checkpoints.size(); ++k) {
      SCOPED_TRACE(k);
      TrainCheckpointing resume;
      resume.resume_from = saved.checkpoints[k];
      const absl::StatusOr<GaussianTrainResult> resumed =
          TrainGaussianPpo(c, nullptr, nullptr, &resume);
      ASSERT_TRUE(resumed.ok()) << resumed.status();
      EXPECT_TRUE(resumed->resume.resume_error.ok()) << resumed->resume.resume_error;
      ExpectSameRun(*plain, *resumed);
    }
    // A discrete trainer's checkpoint is not one of these.
    TrainCheckpointing foreign;
    PpoConfig discrete = *PpoPreset("CartPole-v1");
    Saved d;
    SaveEveryIteration(&d);
    discrete.total_timesteps = 2 * discrete.n_steps * discrete.num_envs;
    ASSERT_TRUE(TrainPpo(discrete, nullptr, nullptr, &d.hooks).ok());
    foreign.resume_from = d.checkpoints.at(0);
    const absl::StatusOr<GaussianTrainResult> r = TrainGaussianPpo(c, nullptr, nullptr, &foreign);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->resume.resume_error.code(), absl::StatusCode::kFailedPrecondition);
    ExpectSameRun(*plain, *r);
  }
}

TEST(TrainCheckpointTest, UnusableCheckpointsAreReportedAndTrainingStartsAfresh) {
  const PpoConfig c = Small("MountainCar-v0");
  const absl::StatusOr<TrainResult> plain = TrainPpo(c);
  ASSERT_TRUE(plain.ok());
  Saved saved;
  SaveEveryIteration(&saved);
  ASSERT_TRUE(TrainPpo(c, nullptr, nullptr, &saved.hooks).ok());
  const std::string good = saved.checkpoints[3];

  std::string truncated = good.substr(0, good.size() - 9);
  std::string garbage = "not a checkpoint at all";
  std::string extra = good + "x";
  for (const std::string* bad : {&truncated, &garbage, &extra}) {
    TrainCheckpointing resume;
    resume.resume_from = *bad;
    const absl::StatusOr<TrainResult> r = TrainPpo(c, nullptr, nullptr, &resume);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->resume.resume_error.code(), absl::StatusCode::kDataLoss) << r->resume.resume_error;
    EXPECT_EQ(r->resume.resumed_timesteps, 0);
    ExpectSameRun(*plain, *r);
  }

  // A checkpoint of another seed is another configuration.
  PpoConfig other = c;
  other.seed = 8;
  TrainCheckpointing resume;
  resume.resume_from = good;
  const absl::StatusOr<TrainResult> r = TrainPpo(other, nullptr, nullptr, &resume);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->resume.resume_error.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(r->resume.resume_error.message()).find("another configuration"),
            std::string::npos);
  EXPECT_EQ(r->teacher.ToJson().dump(), TrainPpo(other)->teacher.ToJson().dump());
}

TEST(TrainCheckpointTest, ASaveErrorStopsTrainingWithIt) {
  TrainCheckpointing hooks;
  hooks.due = [] { return true; };
  hooks.save = [](std::string) { return absl::UnavailableError("disk gone"); };
  const absl::StatusOr<TrainResult> r = TrainPpo(Small("CartPole-v1"), nullptr, nullptr, &hooks);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
}

TEST(ByteCodecTest, RoundTripsExactBitsAndRefusesTruncation) {
  util::ByteWriter w;
  w.F64(-0.0);
  w.F32(1.0f / 3.0f);
  w.I64(-5);
  w.F64s(std::vector<double>{1e-310, 2.5});
  w.Bytes("abc");
  const std::string bytes = w.Take();
  util::ByteReader r(bytes, "test");
  EXPECT_TRUE(std::signbit(r.F64()));
  EXPECT_EQ(r.F32(), 1.0f / 3.0f);
  EXPECT_EQ(r.I64(), -5);
  EXPECT_EQ(r.F64s(), (std::vector<double>{1e-310, 2.5}));
  EXPECT_EQ(r.Bytes(), "abc");
  EXPECT_TRUE(r.status(/*require_end=*/true).ok());

  util::ByteReader cut(std::string_view(bytes).substr(0, 10), "test");
  cut.F64();
  cut.F32();
  EXPECT_EQ(cut.I64(), 0);
  EXPECT_EQ(cut.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(std::string(cut.status().message()).find("test: truncated"), std::string::npos);
  // A huge stored length is refused before anything is allocated.
  util::ByteWriter huge;
  huge.U64(uint64_t{1} << 60);
  const std::string h = huge.Take();
  util::ByteReader hr(h, "test");
  EXPECT_TRUE(hr.F64s().empty());
  EXPECT_FALSE(hr.ok());
}

}  // namespace
}  // namespace xrl::rl
