#include "core/students/impurity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace xrl::students {
namespace {

TEST(ImpurityTest, GiniAnalyticValues) {
  EXPECT_DOUBLE_EQ(Impurity(Criterion::kGini, std::vector<double>{7, 0}, 7), 0.0);  // pure
  EXPECT_DOUBLE_EQ(Impurity(Criterion::kGini, std::vector<double>{5, 5}, 10), 0.5);
  for (int k = 2; k <= 6; ++k) {
    const std::vector<double> even(k, 3.0);
    EXPECT_NEAR(Impurity(Criterion::kGini, even, 3.0 * k), 1.0 - 1.0 / k, 1e-15) << k;
  }
  // 1 - (0.25^2 + 0.75^2) = 0.375, with weighted counts.
  EXPECT_DOUBLE_EQ(Impurity(Criterion::kGini, std::vector<double>{0.5, 1.5}, 2.0), 0.375);
}

TEST(ImpurityTest, EntropyAnalyticValuesInBits) {
  EXPECT_DOUBLE_EQ(Impurity(Criterion::kEntropy, std::vector<double>{0, 4, 0}, 4), 0.0);
  EXPECT_DOUBLE_EQ(Impurity(Criterion::kEntropy, std::vector<double>{2, 2}, 4), 1.0);
  EXPECT_NEAR(Impurity(Criterion::kEntropy, std::vector<double>{1, 1, 1, 1}, 4), 2.0, 1e-15);
  EXPECT_NEAR(Impurity(Criterion::kEntropy, std::vector<double>{1, 3}, 4),
              -(0.25 * std::log2(0.25) + 0.75 * std::log2(0.75)), 1e-15);
}

TEST(ImpurityTest, ParseCriterionNamesAllowedValues) {
  EXPECT_EQ(*ParseCriterion("entropy"), Criterion::kEntropy);
  const auto bad = ParseCriterion("log_loss");
  EXPECT_NE(bad.status().message().find("gini, entropy"), std::string::npos);
}

}  // namespace
}  // namespace xrl::students
