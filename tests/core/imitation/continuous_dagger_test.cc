// DAgger with continuous labels, with a hand-written MountainCarContinuous-v0 controller.
#include "core/imitation/continuous_dagger.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/data/continuous_collector.h"
#include "core/envs/registry.h"
#include "core/imitation/action_values.h"
#include "core/students/cart.h"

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
    students::CartOptions o = students::RegressionCartDefaults();
    o.max_depth = depth;
    return students::FitCart(d, o, w);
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

TEST(ContinuousDaggerTest, CandidateActionsAreTheTeachersAndAGridOverTheBounds) {
  envs::BoxSpace box;
  box.low = {-1.f};
  box.high = {1.f};
  const std::vector<float> own = {0.3f};
  const std::vector<std::vector<float>> c = CandidateActions(box, own);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0], own);
  const std::vector<float> grid = {-1.f, -0.5f, 0.f, 0.5f, 1.f};
  for (int g = 0; g < 5; ++g) EXPECT_EQ(c[1 + g], std::vector<float>{grid[g]});
}

// VIPER for continuous actions: every visited state weighted by the gap of Q over the candidate
// actions (checked against ContinuousActionValues from the same state), deterministic; the
// critic estimator is refused for a teacher without a value function.
TEST(ContinuousDaggerTest, ViperWeightsEveryStateByItsActionGap) {
  DaggerOptions o = Small();
  o.viper = true;
  EXPECT_EQ(RunContinuousDagger(KinkedPump(), TreeFitter(2), o).status().code(),
            absl::StatusCode::kFailedPrecondition);
  o.q.estimator = QEstimator::kRollout;
  o.q.horizon = 10;
  o.iterations = 2;
  o.steps_per_iteration = 400;
  const KinkedPump teacher;
  const auto r = RunContinuousDagger(teacher, TreeFitter(2), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->weights.size(), static_cast<size_t>(r->dataset.size()));
  const auto [lo, hi] = std::minmax_element(r->weights.begin(), r->weights.end());
  EXPECT_GE(*lo, 0.0);
  EXPECT_GT(*hi, *lo);  // the action matters more in some states than in others
  EXPECT_GT(r->rounds.back().mean_weight, 0.0);
  // Row 0 is the first state of the rollout (reset with rollout_seed): its weight by hand.
  auto env = *envs::MakeEnv("MountainCarContinuous-v0");
  std::vector<float> obs(2), label(1);
  env->Reset(o.rollout_seed, obs);
  ASSERT_EQ(std::vector<float>(r->dataset.row(0).begin(), r->dataset.row(0).end()), obs);
  teacher.Act(obs, label);
  const auto q =
      ContinuousActionValues(*env, teacher, CandidateActions(env->spec().action_box, label), o.q);
  ASSERT_TRUE(q.ok()) << q.status();
  EXPECT_EQ(r->weights[0], ActionGap(*q));
  const auto again = RunContinuousDagger(teacher, TreeFitter(2), o);
  EXPECT_EQ(again->weights, r->weights);
  EXPECT_TRUE(again->best->Equal(*r->best));
}

}  // namespace
}  // namespace xrl::imitation
