#include "core/students/policy_file.h"

#include <gtest/gtest.h>

#include "core/students/cart.h"
#include "core/students/linear_regression.h"
#include "core/students/logistic_regression.h"
#include "tests/core/students/car_data.h"

namespace xrl::students {
namespace {

data::Dataset TwoRows() {
  data::Dataset d;
  d.env_id = "CartPole-v1";
  d.obs_dim = 4;
  d.num_actions = 2;
  d.obs = {0, 0, -0.1f, 0, 0, 0, 0.1f, 0};
  d.actions = {0, 1};
  return d;
}

TEST(PolicyFileTest, DispatchesOnTheFormat) {
  const DecisionTree tree = *FitCart(TwoRows(), CartOptions());
  absl::StatusOr<std::unique_ptr<rl::Policy>> p = PolicyFromJson(tree.ToJson());
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NE(dynamic_cast<const DecisionTree*>(p->get()), nullptr);
  const LogisticRegression model = *FitLogisticRegression(TwoRows(), {});
  p = PolicyFromJson(model.ToJson());
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NE(dynamic_cast<const LogisticRegression*>(p->get()), nullptr);
}

TEST(PolicyFileTest, BadFormatsAreErrorsNotExceptions) {
  auto error = [](const nlohmann::json& j) {
    absl::StatusOr<std::unique_ptr<rl::Policy>> p;
    EXPECT_NO_THROW(p = PolicyFromJson(j));
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(p.status().message());
  };
  EXPECT_EQ(error(nlohmann::json{{"format", 5}}), "format: must be a string, got 5");
  EXPECT_EQ(error(nlohmann::json::object()), "format: required key is missing");
  EXPECT_EQ(error(nlohmann::json(1.5)), "must be a JSON object, got 1.5");
  EXPECT_EQ(error(nlohmann::json{{"format", "xrl.dataset"}}),
            "format: must be \"xrl.ppo_teacher\", \"xrl.decision_tree\" or "
            "\"xrl.logistic_regression\" for a saved policy, got \"xrl.dataset\"");
  EXPECT_EQ(error(nlohmann::json{{"format", "xrl.decision_tree"}, {"version", "1"}}),
            "version: must be an integer, got \"1\"");
}

using fixtures::CarData;

TEST(ContinuousPolicyFileTest, LoadsEveryContinuousFormat) {
  const auto d = CarData({{-0.5f, -0.02f}, {-0.4f, 0.01f}, {-0.3f, 0.03f}}, {0.1f, -0.7f, 0.4f});
  const RegressionTree tree = *FitCart(d, RegressionCartDefaults());
  const LinearStudent linear = *FitLinearRegression(d, {});
  for (const nlohmann::json& j : {tree.ToJson(), linear.ToJson()}) {
    auto loaded = PolicyFromJson<rl::Box>(j);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ((*loaded)->env_id(), "MountainCarContinuous-v0");
    std::vector<float> a(1), b(1);
    (*loaded)->Act(d.row(1), a);
    (j["format"] == "xrl.regression_tree" ? static_cast<const rl::ContinuousPolicy&>(tree) : linear)
        .Act(d.row(1), b);
    EXPECT_EQ(a, b);
  }
  const auto bad = PolicyFromJson<rl::Box>({{"format", "xrl.decision_tree"}});
  EXPECT_NE(bad.status().message().find("xrl.regression_tree"), std::string::npos);
}

}  // namespace
}  // namespace xrl::students
