#include "core/rl/running_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/random/pcg64.h"

namespace xrl::rl {
namespace {

TEST(RunningMeanStdTest, BatchedUpdatesEqualStatisticsOfAllData) {
  random::Pcg64 rng(6);
  RunningMeanStd stats(2);
  std::vector<double> all0, all1;
  for (int batch = 0; batch < 7; ++batch) {
    std::vector<float> rows;
    const int n = 3 + batch;
    for (int r = 0; r < n; ++r) {
      rows.push_back(static_cast<float>(rng.NextDouble() * 4 - 1));
      rows.push_back(static_cast<float>(rng.NextDouble() * 0.1 + 5));
      all0.push_back(rows[rows.size() - 2]);
      all1.push_back(rows.back());
    }
    stats.Update(rows, n);
  }
  auto mean_var = [](const std::vector<double>& v) {
    double m = 0, s = 0;
    for (double x : v) m += x / v.size();
    for (double x : v) s += (x - m) * (x - m) / v.size();
    return std::pair{m, s};
  };
  // The 1e-4 prior count (mean 0, var 1) shifts the results by ~1e-4 relative.
  const auto [m0, v0] = mean_var(all0);
  const auto [m1, v1] = mean_var(all1);
  EXPECT_NEAR(stats.mean()[0], m0, 1e-4);
  EXPECT_NEAR(stats.mean()[1], m1, 1e-3);
  EXPECT_NEAR(stats.var()[0], v0, 1e-3);
  EXPECT_NEAR(stats.var()[1], v1, 3e-3);
  EXPECT_NEAR(stats.count(), static_cast<double>(all0.size()), 1e-3);
}

TEST(ObservationNormalizerTest, NormalisesAndClips) {
  ObservationNormalizer norm(1, 2.0);
  const std::vector<float> data = {1, 3, 1, 3};  // mean 2, var 1
  norm.Update(data, 4);
  std::vector<float> out(3);
  norm.Normalize(std::vector<float>{2, 3, 100}, out);
  EXPECT_NEAR(out[0], 0.0, 1e-4);
  EXPECT_NEAR(out[1], 1.0, 1e-3);
  EXPECT_EQ(out[2], 2.0f);  // clipped
}

TEST(ObservationNormalizerTest, JsonRoundTripIsExact) {
  ObservationNormalizer norm(2, 10.0);
  norm.Update(std::vector<float>{0.1f, 2.5f, -0.3f, 7.25f}, 2);
  ObservationNormalizer back;
  ASSERT_TRUE(back.FromJson(nlohmann::json::parse(norm.ToJson().dump())).ok());
  EXPECT_EQ(back.stats().mean(), norm.stats().mean());
  EXPECT_EQ(back.stats().var(), norm.stats().var());
  EXPECT_EQ(back.stats().count(), norm.stats().count());
  EXPECT_FALSE(back.FromJson(nlohmann::json{{"clip", 1}}).ok());
}

TEST(ObservationNormalizerTest, BadJsonIsAnErrorNamingTheKeyAndChangesNothing) {
  ObservationNormalizer norm(2, 5.0);
  norm.Update(std::vector<float>{0.1f, 2.5f}, 1);
  const nlohmann::json good = norm.ToJson();
  ObservationNormalizer back;
  ASSERT_TRUE(back.FromJson(good).ok());
  nlohmann::json j = good;
  j["stats"]["var"][0] = -0.5;
  EXPECT_EQ(std::string(back.FromJson(j).message()), "stats: var: entry 0 is -0.5: must be >= 0");
  j = good;
  j["stats"]["mean"].push_back(1.0);
  EXPECT_EQ(std::string(back.FromJson(j).message()), "stats: var: has 2 entries, mean has 3");
  j = good;
  j["stats"]["count"] = "many";
  EXPECT_EQ(std::string(back.FromJson(j).message()),
            "stats: count: must be a number, got \"many\"");
  j = good;
  j["clip"] = -1.0;
  EXPECT_EQ(std::string(back.FromJson(j).message()), "clip: must be > 0, got -1");
  j = good;
  j.erase("stats");
  EXPECT_EQ(std::string(back.FromJson(j).message()), "stats: required key is missing");
  EXPECT_EQ(back.ToJson(), good);  // the failed reads left it as the good one made it
}

TEST(RewardNormalizerTest, ScalesByReturnStdAndRestartsOnEnd) {
  RewardNormalizer norm(1, 1.0, 5.0);
  std::vector<double> r = {1.0};
  const std::vector<unsigned char> no = {0}, yes = {1};
  for (int i = 0; i < 50; ++i) {
    r = {1.0};
    norm.Apply(r, i % 10 == 9 ? yes : no);
  }
  // Returns cycle 1..10: their std is about 2.9, so a reward of 1 becomes about 0.35.
  EXPECT_GT(r[0], 0.2);
  EXPECT_LT(r[0], 0.6);
}

}  // namespace
}  // namespace xrl::rl
