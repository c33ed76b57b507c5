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
  EXPECT_EQ(*DatasetAgreement(pd, held_out), 1.0);
  auto on_policy = StudentStateAgreement(pd, pd, {5, 10000});
  ASSERT_TRUE(on_policy.ok());
  EXPECT_EQ(on_policy->agreement, 1.0);
  EXPECT_EQ(on_policy->states, 5 * 500);  // the controller balances for the full 500 steps
}

TEST(FidelityTest, AConstantStudentAgreesOnlyWithItsOwnAction) {
  const CartPolePdPolicy pd;
  const ConstantPolicy right("CartPole-v1", 4, 2, 1);
  const data::Dataset held_out = *data::Collect(pd, {2000, 5});
  int ones = 0;
  for (int a : held_out.actions) ones += a;
  EXPECT_DOUBLE_EQ(*DatasetAgreement(right, held_out), static_cast<double>(ones) / 2000);
  auto on_policy = StudentStateAgreement(right, pd, {3, 0});
  ASSERT_TRUE(on_policy.ok());
  EXPECT_LT(on_policy->agreement, 1.0);
  EXPECT_LT(on_policy->student_returns.mean, 100.0);
  const ConstantPolicy car("MountainCar-v0", 2, 3, 1);
  EXPECT_FALSE(DatasetAgreement(car, held_out).ok());
}

}  // namespace
}  // namespace xrl::eval
