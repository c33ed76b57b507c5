// DAgger with continuous labels, with a hand-written MountainCarContinuous-v0 controller.
#include "core/imitation/continuous_dagger.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/data/continuous_collector.h"
#include "core/students/regression_cart.h"

namespace xrl::imitation {
namespace {

// +-0.6 along the velocity, but full force while left of -0.9 (a kink a depth-1 tree misses).
class KinkedPump final : public rl::ContinuousPolicy {
 public:
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 1; }
  void Act(std::span<const float> obs, std::span<float> action) const override {
    const float force = obs[0] < -0.9f ? 1.f : 0.6f;
    action[0] = obs[1] >= 0.f ? force : -force;
  }

 private:
  std::string id_ = "MountainCarContinuous-v0";
};

ContinuousStudentFitter<students::RegressionTree> TreeFitter(int depth) {
  return [depth](const data::ContinuousDataset& d, std::span<const double> w) {
    students::RegressionCartOptions o;
    o.max_depth = depth;
    return students::FitRegressionCart(d, o, w);
  };
}

DaggerOptions Small() {
  DaggerOptions o;
  o.iterations = 3;
  o.steps_per_iteration = 1500;
  o.eval_episodes = 5;
  return o;
}

TEST(ContinuousDaggerTest, RoundZeroIsBehaviourCloningAndRoundsAggregate) {
  const KinkedPump teacher;
  const auto r = RunContinuousDagger(teacher, TreeFitter(3), Small());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->rounds.size(), 3u);
  EXPECT_EQ(r->rounds[0].beta, 1.0);
  EXPECT_EQ(r->rounds[0].teacher_share, 1.0);
  EXPECT_EQ(r->rounds[2].rows, 4500);
  EXPECT_LT(r->rounds[1].teacher_share, 0.7);
  // Round 0's data are the collected dataset exactly (same seeds).
  const auto bc = *data::CollectContinuous(teacher, {.steps = 1500, .seed = 20000});
  EXPECT_TRUE(std::equal(bc.actions.begin(), bc.actions.end(), r->dataset.actions.begin()));
  EXPECT_TRUE(std::equal(bc.obs.begin(), bc.obs.end(), r->dataset.obs.begin()));
  ASSERT_TRUE(r->best.has_value());
  EXPECT_GT(r->rounds[r->best_iteration].eval_mean_return, 90.0);
  EXPECT_GT(r->rounds.back().train_r_squared, 0.9);
  // Deterministic.
  const auto again = RunContinuousDagger(teacher, TreeFitter(3), Small());
  EXPECT_TRUE(again->best->Equal(*r->best));
}

TEST(ContinuousDaggerTest, ViperIsRefused) {
  DaggerOptions o = Small();
  o.viper = true;
  EXPECT_EQ(RunContinuousDagger(KinkedPump(), TreeFitter(2), o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace xrl::imitation
