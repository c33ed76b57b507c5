// Linear student and R^2: analytic cases, ridge shrinkage, clipping and round trips.
#include "core/students/linear_regression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "core/data/dataset_io.h"
#include "core/students/r_squared.h"
#include "tests/core/students/car_data.h"

namespace xrl::students {
namespace {

using fixtures::CarData;

TEST(LinearRegressionTest, RecoversAnExactLinearLawAndRidgeShrinks) {
  // action = 0.25 + 2 x - 10 v exactly (values chosen to be exact in float32 and double).
  std::vector<std::pair<float, float>> obs = {
      {-0.5f, 0.0f}, {-0.25f, 0.015625f}, {0.f, -0.03125f}, {0.25f, 0.0625f}, {-1.f, 0.f}};
  std::vector<float> actions;
  for (const auto& [x, v] : obs) actions.push_back(0.25f + 2 * x - 10 * v);
  const auto d = CarData(obs, actions);
  const LinearStudent ls = *FitLinearRegression(d, {});
  EXPECT_NEAR(ls.coef()[0], 2.0, 1e-12);
  EXPECT_NEAR(ls.coef()[1], -10.0, 1e-11);
  EXPECT_NEAR(ls.intercept()[0], 0.25, 1e-12);
  const LinearStudent ridge = *FitLinearRegression(d, {.alpha = 1.0});
  EXPECT_LT(std::abs(ridge.coef()[1]), 10.0);
  std::vector<double> pred;
  for (int i = 0; i < d.size(); ++i) {
    double p = 0;
    ls.Predict(d.row(i), {&p, 1});
    pred.push_back(p);
  }
  EXPECT_NEAR(RSquared(std::vector<double>(actions.begin(), actions.end()), pred, 1), 1.0, 1e-12);
  std::vector<float> a(1);
  const std::vector<float> far = {0.6f, -0.07f};  // 0.25 + 1.2 + 0.7 = 2.15: clipped
  ls.Act(far, a);
  EXPECT_EQ(a[0], 1.f);
  const auto back = LinearStudent::FromJson(nlohmann::json::parse(ls.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(ls));
  EXPECT_FALSE(LinearRegressionOptions{.alpha = -1.0}.Validate().ok());
}

TEST(RSquaredTest, ConventionsOfScikitLearn) {
  const std::vector<double> y = {1.0, 2.0, 3.0};
  EXPECT_EQ(RSquared(y, y, 1), 1.0);
  const std::vector<double> mean = {2.0, 2.0, 2.0};
  EXPECT_EQ(RSquared(y, mean, 1), 0.0);
  EXPECT_EQ(RSquared(mean, mean, 1), 1.0);
  const std::vector<double> off = {2.0, 2.0, 2.5};
  EXPECT_EQ(RSquared(mean, off, 1), 0.0);
}

TEST(ContinuousDatasetJsonTest, RoundTripsExactly) {
  auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.1f, -0.7f});
  d.episode_ids = {0, 1};
  const auto back =
      data::DatasetFromJson<rl::Box>(nlohmann::json::parse(data::DatasetToJson(d).dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->episode_ids, d.episode_ids);
  nlohmann::json wrong = data::DatasetToJson(d);
  wrong["action_dim"] = 2;
  EXPECT_FALSE(data::DatasetFromJson<rl::Box>(wrong).ok());
}

TEST(ContinuousCsvTest, RoundTripsAndRefusesTheOtherKind) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}}, {0.1f, -0.7f});
  const std::string csv = data::FormatCsv(d);
  const auto back = data::ParseCsv<rl::Box>(csv, "MountainCarContinuous-v0");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->obs, d.obs);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(data::ParseCsv<rl::Box>(csv, "MountainCar-v0").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(data::ParseCsv(csv, "MountainCarContinuous-v0").status().code(),
            absl::StatusCode::kInvalidArgument);
  const auto nan =
      data::ParseCsv<rl::Box>("obs_0,obs_1,action\n0,0,nan\n", "MountainCarContinuous-v0");
  EXPECT_NE(nan.status().message().find("line 2, column 3"), std::string::npos) << nan.status();
  const auto probs =
      data::ParseCsv<rl::Box>("obs_0,obs_1,action,prob_0\n0,0,0,1\n", "MountainCarContinuous-v0");
  EXPECT_FALSE(probs.ok());
}

}  // namespace
}  // namespace xrl::students
