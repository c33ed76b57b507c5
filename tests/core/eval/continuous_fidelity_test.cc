// Continuous-action collection, evaluation and fidelity with a hand-written controller.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/eval/fidelity.h"
#include "core/students/cart.h"

namespace xrl::eval {
namespace {

// MountainCarContinuous-v0's "half" controller of the golden set: +-0.6 along the velocity
// (scores about 95.5 per episode).
class HalfPump final : public rl::ContinuousPolicy {
 public:
  explicit HalfPump(float force = 0.6f) : force_(force) {}
  const std::string& env_id() const override { return id_; }
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 1; }
  void Act(std::span<const float> obs, std::span<float> action) const override {
    action[0] = obs[1] >= 0.f ? force_ : -force_;
  }

 private:
  std::string id_ = "MountainCarContinuous-v0";
  float force_;
};

TEST(ContinuousEvaluateTest, TheHalfPumpSolvesMountainCarContinuous) {
  const auto r = Evaluate(HalfPump(), {20, 10000});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->mean, 93.0);
  EXPECT_LT(r->mean, 97.0);
  EXPECT_TRUE(r->solved);
  EXPECT_EQ(r->reward_threshold, 90.0);
  for (int length : r->lengths) EXPECT_LT(length, 999);
}

TEST(ContinuousCollectorTest, RecordsTheActionsPerEpisode) {
  const auto d = data::Collect(HalfPump(), {.steps = 500, .seed = 20000});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->size(), 500);
  EXPECT_TRUE(d->Validate().ok());
  for (float a : d->actions) EXPECT_EQ(std::abs(a), 0.6f);
  EXPECT_EQ(d->episode_ids.front(), 0);
  EXPECT_GT(d->episode_ids.back(), 0);  // episodes of about 120 steps
  EXPECT_TRUE(d->values.empty());
}

TEST(ContinuousFidelityTest, AClonedControllerIsPerfectAndAnotherIsNot) {
  const HalfPump teacher;
  const auto d = *data::Collect(teacher, {.steps = 2000, .seed = 20000});
  students::CartOptions o = students::RegressionCartDefaults();
  o.max_depth = 1;
  const students::RegressionTree tree = *students::FitCart(d, o);
  const auto on_data = DatasetFidelity<rl::Box>(tree, d);
  ASSERT_TRUE(on_data.ok()) << on_data.status();
  EXPECT_NEAR(on_data->mean_abs_difference, 0.0, 1e-7);
  EXPECT_NEAR(on_data->r_squared, 1.0, 1e-9);
  const auto own = StudentStateFidelity<rl::Box>(tree, teacher, {5, 10000});
  ASSERT_TRUE(own.ok()) << own.status();
  EXPECT_NEAR(own->fidelity.mean_abs_difference, 0.0, 1e-7);
  EXPECT_GT(own->student_returns.mean, 90.0);
  // A full-force pump differs by 0.4 everywhere; its R^2 against the +-0.6 teacher is 1 - 0.16 /
  // 0.36 < 1 (the variance of +-0.6 is 0.36 when both signs are about equally common).
  const auto other = StudentStateFidelity<rl::Box>(HalfPump(1.f), teacher, {5, 10000});
  ASSERT_TRUE(other.ok());
  EXPECT_NEAR(other->fidelity.mean_abs_difference, 0.4, 1e-6);
  EXPECT_LT(other->fidelity.r_squared, 0.7);
  EXPECT_GT(other->fidelity.r_squared, 0.3);
}

}  // namespace
}  // namespace xrl::eval
