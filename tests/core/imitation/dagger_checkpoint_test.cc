// Resumable DAgger and VIPER: a run resumed from the checkpoint of any round ends with the same
// best student, rounds, dataset and weights as a run never interrupted; unusable checkpoints
// are reported and the run starts afresh.
#include "core/imitation/dagger_checkpoint.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/students/cart.h"
#include "core/util/file_io.h"
#include "tests/fake_policies.h"
#include "tests/testdata_path.h"

namespace xrl::imitation {
namespace {

struct Saved {
  std::vector<std::string> checkpoints;
  rl::TrainCheckpointing hooks;
};

void SaveEveryRound(Saved* saved) {
  saved->hooks.due = [] { return true; };
  saved->hooks.save = [saved](std::string bytes) {
    saved->checkpoints.push_back(std::move(bytes));
    return absl::OkStatus();
  };
}

template <typename Result>
void ExpectSameRun(const Result& a, const Result& b) {
  EXPECT_EQ(a.best->ToJson().dump(), b.best->ToJson().dump());
  EXPECT_EQ(a.best_iteration, b.best_iteration);
  EXPECT_EQ(a.dataset.obs, b.dataset.obs);
  EXPECT_EQ(a.dataset.actions, b.dataset.actions);
  EXPECT_EQ(a.dataset.episode_ids, b.dataset.episode_ids);
  EXPECT_EQ(a.weights, b.weights);
  ASSERT_EQ(a.rounds.size(), b.rounds.size());
  for (size_t i = 0; i < a.rounds.size(); ++i) {
    EXPECT_EQ(a.rounds[i].eval_mean_return, b.rounds[i].eval_mean_return) << i;
    EXPECT_EQ(a.rounds[i].teacher_share, b.rounds[i].teacher_share) << i;
    EXPECT_EQ(a.rounds[i].mean_weight, b.rounds[i].mean_weight) << i;
  }
}

StudentFitter<students::DecisionTree> Tree(int depth) {
  return [depth](const data::Dataset& d, std::span<const double> w) {
    students::CartOptions o;
    o.max_depth = depth;
    return students::FitCart(d, o, w);
  };
}

DaggerOptions Options(bool viper) {
  DaggerOptions o;
  o.iterations = 4;
  o.steps_per_iteration = 300;
  o.eval_episodes = 3;
  o.viper = viper;
  o.q.estimator = QEstimator::kRollout;  // the fake teacher has no critic
  o.q.horizon = 5;
  return o;
}

TEST(DaggerCheckpointTest, DaggerAndViperResumeFromEveryRoundBitForBit) {
  const testing::CartPolePdPolicy teacher;
  for (bool viper : {false, true}) {
    SCOPED_TRACE(viper ? "viper" : "dagger");
    const DaggerOptions o = Options(viper);
    const auto plain = RunDagger(teacher, Tree(2), o);
    ASSERT_TRUE(plain.ok()) << plain.status();
    Saved saved;
    SaveEveryRound(&saved);
    const auto saving = RunDagger(teacher, Tree(2), o, nullptr, {}, &saved.hooks);
    ASSERT_TRUE(saving.ok()) << saving.status();
    ExpectSameRun(*plain, *saving);
    ASSERT_EQ(saved.checkpoints.size(), 3u);  // after every round but the last
    for (size_t k = 0; k < saved.checkpoints.size(); ++k) {
      SCOPED_TRACE(k);
      rl::TrainCheckpointing resume;
      resume.resume_from = saved.checkpoints[k];
      rl::ResumeInfo told;
      resume.on_resume = [&](const rl::ResumeInfo& info) { told = info; };
      int rounds_run = 0;
      const auto resumed = RunDagger(
          teacher, Tree(2), o, nullptr, [&](const DaggerRound&) { ++rounds_run; }, &resume);
      ASSERT_TRUE(resumed.ok()) << resumed.status();
      EXPECT_TRUE(told.resume_error.ok()) << told.resume_error;
      EXPECT_EQ(told.resumed_timesteps, static_cast<int64_t>(k + 1) * o.steps_per_iteration);
      EXPECT_EQ(rounds_run, static_cast<int>(o.iterations - k - 1));
      ExpectSameRun(*plain, *resumed);
    }
  }
}

TEST(DaggerCheckpointTest, UnusableCheckpointsAreToldAndTheRunStartsAfresh) {
  const testing::CartPolePdPolicy teacher;
  const DaggerOptions o = Options(false);
  const auto plain = RunDagger(teacher, Tree(2), o);
  Saved saved;
  SaveEveryRound(&saved);
  ASSERT_TRUE(RunDagger(teacher, Tree(2), o, nullptr, {}, &saved.hooks).ok());
  const std::string good = saved.checkpoints[1];
  struct Case {
    std::string bytes;
    std::string context;
    absl::StatusCode code;
  };
  for (const Case& c : {Case{good.substr(0, good.size() - 3), "", absl::StatusCode::kDataLoss},
                        Case{good + "!", "", absl::StatusCode::kDataLoss},
                        Case{good, "another student", absl::StatusCode::kFailedPrecondition}}) {
    rl::TrainCheckpointing resume;
    resume.resume_from = c.bytes;
    resume.context = c.context;
    absl::Status told;
    resume.on_resume = [&](const rl::ResumeInfo& info) { told = info.resume_error; };
    const auto r = RunDagger(teacher, Tree(2), o, nullptr, {}, &resume);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(told.code(), c.code) << told;
    ExpectSameRun(*plain, *r);
  }
}

// A hand-written MountainCarContinuous-v0 controller (+-0.6 along the velocity).
class Pump final : public rl::ContinuousPolicy {
 public:
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 1; }
  void Act(std::span<const float> obs, std::span<float> action) const override {
    action[0] = obs[1] >= 0.f ? 0.6f : -0.6f;
  }

 private:
  std::string id_ = "MountainCarContinuous-v0";
};

TEST(DaggerCheckpointTest, ContinuousDaggerResumesBitForBitToo) {
  const Pump teacher;
  const StudentFitter<students::RegressionTree> fit = [](const data::ContinuousDataset& d,
                                                         std::span<const double> w) {
    students::CartOptions o = students::RegressionCartDefaults();
    o.max_depth = 2;
    return students::FitCart(d, o, w);
  };
  for (bool viper : {false, true}) {
    SCOPED_TRACE(viper ? "viper" : "dagger");
    const DaggerOptions o = Options(viper);
    const auto plain = RunDagger(teacher, fit, o);
    ASSERT_TRUE(plain.ok()) << plain.status();
    Saved saved;
    SaveEveryRound(&saved);
    ASSERT_TRUE(RunDagger(teacher, fit, o, nullptr, {}, &saved.hooks).ok());
    ASSERT_EQ(saved.checkpoints.size(), 3u);
    for (const std::string& checkpoint : saved.checkpoints) {
      rl::TrainCheckpointing resume;
      resume.resume_from = checkpoint;
      const auto resumed = RunDagger(teacher, fit, o, nullptr, {}, &resume);
      ASSERT_TRUE(resumed.ok()) << resumed.status();
      ExpectSameRun(*plain, *resumed);
    }
    // A discrete run's checkpoint is of another kind.
    const testing::CartPolePdPolicy cartpole;
    Saved discrete;
    SaveEveryRound(&discrete);
    ASSERT_TRUE(RunDagger(cartpole, Tree(2), o, nullptr, {}, &discrete.hooks).ok());
    rl::TrainCheckpointing foreign;
    foreign.resume_from = discrete.checkpoints[0];
    absl::Status told;
    foreign.on_resume = [&](const rl::ResumeInfo& info) { told = info.resume_error; };
    const auto r = RunDagger(teacher, fit, o, nullptr, {}, &foreign);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(told.code(), absl::StatusCode::kFailedPrecondition);
    ExpectSameRun(*plain, *r);
  }
}

// testdata/dagger/*_round2.ckpt are the second checkpoints of the two VIPER runs above
// (Options(true), students of depth 2) as written at d3b8e6c, before the discrete and
// continuous loops were merged: today's code writes the same bytes and resumes from them to the
// uninterrupted run.
template <typename Model, typename Teacher, typename Fit>
void ExpectOldCheckpointStillResumes(const Teacher& teacher, const Fit& fit,
                                     const std::string& file) {
  SCOPED_TRACE(file);
  absl::StatusOr<std::string> old = util::ReadFile(xrl::testing::TestDataPath("dagger/" + file));
  ASSERT_TRUE(old.ok()) << old.status();
  const DaggerOptions o = Options(/*viper=*/true);
  const auto plain = RunDagger<Model>(teacher, fit, o);
  ASSERT_TRUE(plain.ok()) << plain.status();
  Saved saved;
  SaveEveryRound(&saved);
  ASSERT_TRUE(RunDagger<Model>(teacher, fit, o, nullptr, {}, &saved.hooks).ok());
  ASSERT_EQ(saved.checkpoints.size(), 3u);
  EXPECT_TRUE(saved.checkpoints[1] == *old) << "the checkpoint format changed";
  rl::TrainCheckpointing resume;
  resume.resume_from = *old;
  absl::Status told = absl::UnknownError("on_resume not called");
  resume.on_resume = [&](const rl::ResumeInfo& info) { told = info.resume_error; };
  const auto resumed = RunDagger<Model>(teacher, fit, o, nullptr, {}, &resume);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_TRUE(told.ok()) << told;
  ExpectSameRun(*plain, *resumed);
}

TEST(DaggerCheckpointTest, CheckpointsWrittenBeforeTheMergeStillResume) {
  ExpectOldCheckpointStillResumes<students::DecisionTree>(testing::CartPolePdPolicy(), Tree(2),
                                                          "viper_cartpole_round2.ckpt");
  const StudentFitter<students::RegressionTree> fit = [](const data::ContinuousDataset& d,
                                                         std::span<const double> w) {
    students::CartOptions o = students::RegressionCartDefaults();
    o.max_depth = 2;
    return students::FitCart(d, o, w);
  };
  ExpectOldCheckpointStillResumes<students::RegressionTree>(
      Pump(), fit, "viper_mountain_car_continuous_round2.ckpt");
}

}  // namespace
}  // namespace xrl::imitation
