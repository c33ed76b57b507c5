#include "core/export/float32_threshold.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace xrl::exports {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kMax = std::numeric_limits<float>::max();

TEST(Float32AtMostTest, ExactFloatsAreKept) {
  for (float f : {0.0f, -0.0f, 1.0f, -2.5f, 0.1f, kMax, -kMax, 1e-45f, kInf, -kInf}) {
    EXPECT_EQ(Float32AtMost(static_cast<double>(f)), f) << f;
  }
}

TEST(Float32AtMostTest, BetweenTwoFloatsTheLowerOne) {
  // 0.1 as a double lies between two floats; float(0.1) rounds up, so the answer is below it.
  const float up = 0.1f;
  ASSERT_GT(static_cast<double>(up), 0.1);
  EXPECT_EQ(Float32AtMost(0.1), std::nextafter(up, 0.0f));
  // -0.1: float(-0.1) is below -0.1 already, so it is the answer.
  EXPECT_EQ(Float32AtMost(-0.1), -0.1f);
  // A midpoint of two consecutive floats (CART's thresholds): the lower float.
  const float a = 0.3f;
  const float b = std::nextafter(a, 1.0f);
  EXPECT_EQ(Float32AtMost((static_cast<double>(a) + b) / 2.0), a);
}

TEST(Float32AtMostTest, BeyondTheRangeAndNaN) {
  EXPECT_EQ(Float32AtMost(1e300), kMax);
  EXPECT_EQ(Float32AtMost(std::numeric_limits<double>::infinity()), kInf);
  EXPECT_EQ(Float32AtMost(-1e300), -kInf);
  EXPECT_EQ(Float32AtMost(-static_cast<double>(kMax) * 1.0000001), -kInf);
  EXPECT_EQ(Float32AtMost(1e-300), 0.0f);
  EXPECT_EQ(Float32AtMost(-1e-300), -1e-45f);  // the largest float <= a tiny negative
  EXPECT_TRUE(std::isnan(Float32AtMost(std::nan(""))));
}

// The contract, as a property: every float32 near the threshold decides as the double does.
TEST(Float32AtMostTest, DecidesAsTheDoubleComparisonForNearbyFloats) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-10.0, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double t = trial % 2 == 0 ? uniform(rng) : uniform(rng) * 1e-30;
    const float f = Float32AtMost(t);
    float x = static_cast<float>(t);
    for (int k = 0; k < 3; ++k) x = std::nextafter(x, -kInf);
    for (int k = 0; k < 7; ++k, x = std::nextafter(x, kInf)) {
      ASSERT_EQ(x <= f, static_cast<double>(x) <= t) << "t=" << t << " x=" << x;
    }
  }
}

}  // namespace
}  // namespace xrl::exports
