#include "core/eval/fidelity.h"

#include <gtest/gtest.h>

#include "core/data/collector.h"
#include "tests/fake_policies.h"

namespace xrl::eval {
namespace {

using xrl::testing::CartPolePdPolicy;
using xrl::testing::ConstantPolicy;

TEST(FidelityTest, ATeacherAgreesWithItself) {
  const CartPolePdPolicy pd;
  const data::Dataset held_out = *data::Collect(pd, {2000, 5});
  EXPECT_EQ(DatasetFidelity<rl::Discrete>(pd, held_out)->agreement, 1.0);
  auto on_policy = StudentStateFidelity<rl::Discrete>(pd, pd, {5, 10000});
  ASSERT_TRUE(on_policy.ok());
  EXPECT_EQ(on_policy->fidelity.agreement, 1.0);
  EXPECT_EQ(on_policy->fidelity.states, 5 * 500);  // the controller balances for the full 500 steps
}

TEST(FidelityTest, AConstantStudentAgreesOnlyWithItsOwnAction) {
  const CartPolePdPolicy pd;
  const ConstantPolicy right("CartPole-v1", 4, 2, 1);
  const data::Dataset held_out = *data::Collect(pd, {2000, 5});
  int ones = 0;
  for (int a : held_out.actions) ones += a;
  EXPECT_DOUBLE_EQ(DatasetFidelity<rl::Discrete>(right, held_out)->agreement,
                   static_cast<double>(ones) / 2000);
  auto on_policy = StudentStateFidelity<rl::Discrete>(right, pd, {3, 0});
  ASSERT_TRUE(on_policy.ok());
  EXPECT_LT(on_policy->fidelity.agreement, 1.0);
  EXPECT_LT(on_policy->student_returns.mean, 100.0);
  const ConstantPolicy car("MountainCar-v0", 2, 3, 1);
  EXPECT_FALSE(DatasetFidelity<rl::Discrete>(car, held_out).ok());
}

// The weighted agreement counts each pair with its weight; the number of states does not.
TEST(FidelityTest, TheDiscreteMeterWeighsAgreement) {
  FidelityMeter<rl::Discrete> m(2);
  m.Add(1, 1, 3.0);
  m.Add(0, 1, 1.0);
  m.Add(0, 0);
  const Fidelity<rl::Discrete> f = m.Result();
  EXPECT_EQ(f.agreement, 4.0 / 5.0);
  EXPECT_EQ(f.states, 3);
  EXPECT_EQ(FidelityMeter<rl::Discrete>(2).Result().agreement, 0.0);
}

// MAE over components, and R^2 as r2_score: for teacher (1, 2, 3) and student (1, 2, 5) in one
// component, MAE = 2/3, R^2 = 1 - 4 / 2 = -1.
TEST(FidelityTest, TheBoxMeterComputesMaeAndRSquared) {
  FidelityMeter<rl::Box> m(1);
  const float teacher[] = {1.f, 2.f, 3.f}, student[] = {1.f, 2.f, 5.f};
  for (int i = 0; i < 3; ++i) m.Add({&student[i], 1}, {&teacher[i], 1});
  const Fidelity<rl::Box> f = m.Result();
  EXPECT_DOUBLE_EQ(f.mean_abs_difference, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.r_squared, -1.0);
  EXPECT_EQ(f.states, 3);
}

// Both policies of on-policy fidelity must share the environment and its shapes. (Before the two
// kinds were one, the discrete check compared only the environment ids.)
TEST(FidelityTest, StudentAndTeacherOfOtherShapesAreAnError) {
  const CartPolePdPolicy pd;
  const ConstantPolicy three("CartPole-v1", 4, 3, 1);
  EXPECT_EQ(StudentStateFidelity<rl::Discrete>(three, pd, {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  const data::Dataset held_out = *data::Collect(pd, {50, 5});
  EXPECT_EQ(DatasetFidelity<rl::Discrete>(three, held_out).status().code(),
            absl::StatusCode::kInvalidArgument);
  data::Dataset empty = held_out;
  empty.obs.clear();
  empty.actions.clear();
  EXPECT_EQ(DatasetFidelity<rl::Discrete>(pd, empty).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace xrl::eval
