#include "core/imitation/dagger.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "core/data/collector.h"
#include "core/envs/registry.h"
#include "core/eval/evaluate.h"
#include "core/imitation/action_values.h"
#include "core/students/cart.h"
#include "tests/fake_policies.h"

namespace xrl::imitation {
namespace {

// A CART student of depth `depth` (gini for a DecisionTree, squared_error for a RegressionTree).
template <typename Tree = students::DecisionTree>
StudentFitter<Tree> TreeFitter(int depth) {
  return [depth](const eval::DatasetOf<eval::SpaceOf<Tree>>& d, std::span<const double> w) {
    students::CartOptions o =
        Tree::kRegression ? students::RegressionCartDefaults() : students::CartOptions();
    o.max_depth = depth;
    return students::FitCart(d, o, w);
  };
}

DaggerOptions Small(int iterations = 4, int steps_per_iteration = 500) {
  DaggerOptions o;
  o.iterations = iterations;
  o.steps_per_iteration = steps_per_iteration;
  o.eval_episodes = 5;
  return o;
}

TEST(DaggerTest, RoundZeroIsTheBehaviourCloningDataset) {
  const testing::CartPolePdPolicy teacher;
  DaggerOptions options = Small();
  options.iterations = 1;
  auto r = RunDagger(teacher, TreeFitter(2), options);
  ASSERT_TRUE(r.ok()) << r.status();
  const data::Dataset bc = *data::Collect(teacher, {500, 20000});
  EXPECT_EQ(r->dataset.obs, bc.obs);
  EXPECT_EQ(r->dataset.actions, bc.actions);
  EXPECT_EQ(r->best_iteration, 0);
  students::CartOptions cart;
  cart.max_depth = 2;
  EXPECT_TRUE(r->best->Equal(*students::FitCart(bc, cart)));
}

TEST(DaggerTest, RoundsAggregateMixTheStudentInAndKeepTheBest) {
  const testing::CartPolePdPolicy teacher;
  auto r = RunDagger(teacher, TreeFitter(2), Small());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->rounds.size(), 4u);
  int best = 0;
  for (int i = 0; i < 4; ++i) {
    const DaggerRound& round = r->rounds[i];
    EXPECT_EQ(round.iteration, i);
    EXPECT_EQ(round.rows, 500 * (i + 1));
    EXPECT_DOUBLE_EQ(round.beta, i == 0 ? 1.0 : std::pow(0.5, i));
    // Per-step coin flips: the teacher's share is near beta (exactly 1 in round 0).
    EXPECT_NEAR(round.teacher_share, round.beta, i == 0 ? 0.0 : 0.1) << i;
    if (round.eval_mean_return > r->rounds[best].eval_mean_return) best = i;
  }
  EXPECT_EQ(r->best_iteration, best);
  EXPECT_EQ(r->dataset.size(), 2000);
  // Every label is the teacher's action in that state.
  for (int i = 0; i < r->dataset.size(); ++i) {
    ASSERT_EQ(r->dataset.actions[i], teacher.Act(r->dataset.row(i))) << i;
  }
  // The same options give the same result.
  auto again = RunDagger(teacher, TreeFitter(2), Small());
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->best->Equal(*r->best));
  EXPECT_EQ(again->dataset.obs, r->dataset.obs);
}

TEST(DaggerTest, DaggerRecoversWhereBehaviourCloningCompoundsErrors) {
  // Seeded: the depth-2 tree cloned from the teacher's own states drifts off; DAgger's, trained
  // also on the states that drift visits, balances longer.
  const testing::CartPolePdPolicy teacher;
  DaggerOptions options;
  options.iterations = 6;
  options.steps_per_iteration = 2000;
  auto r = RunDagger(teacher, TreeFitter(2), options);
  ASSERT_TRUE(r.ok()) << r.status();
  const data::Dataset bc = *data::Collect(teacher, {2000, 20000});
  students::CartOptions cart;
  cart.max_depth = 2;
  const double bc_return = eval::Evaluate(*students::FitCart(bc, cart), {100, 10000})->mean;
  const double dagger_return = eval::Evaluate(*r->best, {100, 10000})->mean;
  // Measured 41.9 and 281.5; deterministic, so the margin only guards against regressions.
  EXPECT_GE(dagger_return, bc_return + 100.0) << "bc " << bc_return << ", dagger " << dagger_return;
}

TEST(DaggerTest, ViperWeightsEveryStateByItsActionGap) {
  const testing::CartPolePdPolicy teacher;
  DaggerOptions options = Small();
  options.viper = true;
  // The hand-written teacher has no critic: the look-ahead estimator is refused, rollouts work.
  EXPECT_EQ(RunDagger(teacher, TreeFitter(2), options).status().code(),
            absl::StatusCode::kFailedPrecondition);
  options.q.estimator = QEstimator::kRollout;
  options.q.horizon = 3;
  auto r = RunDagger(teacher, TreeFitter(2), options);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->weights.size(), 2000u);
  // Reward 1 per step, the terminating one included: Q(s, a) lies in [1, 1 + g + g^2 + g^3], so
  // the gap is at most g + g^2 + g^3; it is positive where a wrong push ends the episode soon.
  const double g = options.q.gamma;
  int positive = 0;
  for (double w : r->weights) {
    EXPECT_GE(w, 0.0);
    EXPECT_LE(w, g + g * g + g * g * g + 1e-12);
    positive += w > 0.0;
  }
  EXPECT_GT(positive, 0);
  EXPECT_LT(positive, 2000);
}

TEST(DaggerTest, OptionsValidateAndMapToJson) {
  DaggerOptions o;
  o.iterations = 0;
  EXPECT_NE(o.Validate().message().find("iterations = 0 is out of range: allowed 1..100"),
            std::string::npos);
  o = {};
  o.beta_decay = 1.5;
  EXPECT_NE(o.Validate().message().find("beta_decay"), std::string::npos);
  o = {};
  ASSERT_TRUE(ApplyJson({{"iterations", 3}, {"q_estimator", "rollout"}, {"gamma", 0.9}}, &o).ok());
  EXPECT_EQ(o.iterations, 3);
  EXPECT_EQ(o.q.estimator, QEstimator::kRollout);
  DaggerOptions back;
  ASSERT_TRUE(ApplyJson(ToJson(o), &back).ok());
  EXPECT_EQ(ToJson(back), ToJson(o));
  EXPECT_NE(ApplyJson({{"colour", 1}}, &o).message().find("colour: unknown key"),
            std::string::npos);
  EXPECT_FALSE(ApplyJson({{"iterations", "many"}}, &o).ok());
}

TEST(DaggerTest, OptionsJsonRoundTripGivesEqualOptions) {
  DaggerOptions o;
  o.iterations = 4;
  o.steps_per_iteration = 123;
  o.beta_decay = 0.25;
  o.rollout_seed = 18446744073709551615ULL;  // the whole uint64 range, as every seed
  o.eval_episodes = 7;
  o.eval_seed = 9;
  o.seed = 1ULL << 63;
  o.viper = true;
  o.q = {QEstimator::kRollout, 0.95, 33};
  DaggerOptions back;
  ASSERT_TRUE(ApplyJson(nlohmann::json::parse(ToJson(o).dump()), &back).ok());
  EXPECT_EQ(back, o);
}

TEST(DaggerTest, OptionsJsonErrorsNameTheKeyAndLeaveTheOptions) {
  DaggerOptions o;
  auto error = [&](const char* text) {
    return std::string(ApplyJson(nlohmann::json::parse(text), &o).message());
  };
  EXPECT_EQ(error(R"({"iterations": "many"})"), "iterations: must be an integer, got \"many\"");
  EXPECT_EQ(error(R"({"steps_per_iteration": 1099511627776})"),
            "steps_per_iteration: must be an integer in -2147483648..2147483647, got "
            "1099511627776");
  EXPECT_EQ(error(R"({"seed": -1})"),
            "seed: must be an integer in 0..18446744073709551615, got -1");
  EXPECT_EQ(error(R"({"gamma": null})"), "gamma: must be a number, got null");
  EXPECT_EQ(error(R"({"iterations": 3, "q_estimator": "oracle"})"),
            "q_estimator = 'oracle' is not one of: critic, rollout");
  EXPECT_EQ(o, DaggerOptions());
}

// DAgger and VIPER with continuous labels, with a hand-written MountainCarContinuous-v0 controller.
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

TEST(ContinuousDaggerTest, RoundZeroIsBehaviourCloningAndRoundsAggregate) {
  const KinkedPump teacher;
  const auto r = RunDagger(teacher, TreeFitter<students::RegressionTree>(3), Small(3, 1500));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->rounds.size(), 3u);
  EXPECT_EQ(r->rounds[0].beta, 1.0);
  EXPECT_EQ(r->rounds[0].teacher_share, 1.0);
  EXPECT_EQ(r->rounds[2].rows, 4500);
  EXPECT_LT(r->rounds[1].teacher_share, 0.7);
  // Round 0's data are the collected dataset exactly (same seeds).
  const auto bc = *data::Collect(teacher, {.steps = 1500, .seed = 20000});
  EXPECT_TRUE(std::equal(bc.actions.begin(), bc.actions.end(), r->dataset.actions.begin()));
  EXPECT_TRUE(std::equal(bc.obs.begin(), bc.obs.end(), r->dataset.obs.begin()));
  ASSERT_TRUE(r->best.has_value());
  EXPECT_GT(r->rounds[r->best_iteration].eval_mean_return, 90.0);
  EXPECT_GT(r->rounds.back().train_r_squared, 0.9);
  // Deterministic.
  const auto again = RunDagger(teacher, TreeFitter<students::RegressionTree>(3), Small(3, 1500));
  EXPECT_TRUE(again->best->Equal(*r->best));
}

// VIPER for continuous actions: every visited state weighted by the gap of Q over the candidate
// actions (checked against ContinuousActionValues from the same state), deterministic; the
// critic estimator is refused for a teacher without a value function.
TEST(ContinuousDaggerTest, ViperWeightsEveryStateByItsActionGap) {
  DaggerOptions o = Small(3, 1500);
  o.viper = true;
  EXPECT_EQ(RunDagger(KinkedPump(), TreeFitter<students::RegressionTree>(2), o).status().code(),
            absl::StatusCode::kFailedPrecondition);
  o.q.estimator = QEstimator::kRollout;
  o.q.horizon = 10;
  o.iterations = 2;
  o.steps_per_iteration = 400;
  const KinkedPump teacher;
  const auto r = RunDagger(teacher, TreeFitter<students::RegressionTree>(2), o);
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
  const auto again = RunDagger(teacher, TreeFitter<students::RegressionTree>(2), o);
  EXPECT_EQ(again->weights, r->weights);
  EXPECT_TRUE(again->best->Equal(*r->best));
}

}  // namespace
}  // namespace xrl::imitation
