#include "core/explain/decision_explanation.h"

#include <gtest/gtest.h>

#include "absl/strings/str_format.h"
#include "core/data/dataset_io.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"
#include "tests/fake_policies.h"
#include "tests/testdata_path.h"

namespace xrl::explain {
namespace {

data::Dataset CartPoleData() {
  return *data::ReadCsv(xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"),
                        "CartPole-v1");
}

TEST(DecisionExplanationTest, TreePathListsConditionsWithObservedValues) {
  students::CartOptions options;
  options.max_depth = 3;
  const students::DecisionTree tree = *students::FitCart(CartPoleData(), options);
  const std::vector<float> obs = {0.0f, 0.0f, 0.0f, 0.31f};
  auto e = ExplainDecision(tree, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ((*e)["model"], "decision_tree");
  EXPECT_EQ((*e)["action"], tree.Act(obs));
  const nlohmann::json& path = (*e)["path"];
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[0]["name"], "Pole Angular Velocity");
  EXPECT_EQ(path[0]["op"], ">");
  EXPECT_EQ(path[0]["text"],
            absl::StrFormat("Pole Angular Velocity = 0.31 > %.6g", tree.nodes()[0].threshold));
  EXPECT_EQ(path[0]["text"].get<std::string>().substr(0, 34), "Pole Angular Velocity = 0.31 > -0.");
  // Every step is consistent with the observation.
  for (const auto& step : path) {
    const double x = obs[step["feature"].get<int>()];
    EXPECT_EQ(step["op"] == "<=", x <= step["threshold"].get<double>());
  }
  EXPECT_EQ((*e)["leaf"]["node"], tree.Leaf(obs));
}

TEST(DecisionExplanationTest, LogisticContributionsSumToLogits) {
  const students::LogisticRegression model = *students::FitLogisticRegression(CartPoleData(), {});
  const std::vector<float> obs = {0.1f, -0.2f, 0.03f, 0.4f};
  auto e = ExplainDecision(model, obs);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ((*e)["model"], "logistic_regression");
  for (const auto& c : (*e)["contributions"]) {
    double sum = c["intercept"].get<double>();
    for (const auto& f : c["features"]) sum += f["contribution"].get<double>();
    EXPECT_NEAR(sum, c["logit"].get<double>(), 1e-12);
  }
  EXPECT_EQ((*e)["contributions"][1]["action_name"], "Push cart to the right");
}

TEST(DecisionExplanationTest, TeacherReportsValueAndSensitivity) {
  rl::PpoConfig c = *rl::PpoPreset("CartPole-v1");
  c.total_timesteps = 2048;
  const rl::PpoTeacher teacher = rl::TrainPpo(c)->teacher;
  const std::vector<float> obs = {0.0f, 0.1f, 0.02f, -0.3f};
  auto e = ExplainDecision(teacher, obs);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ((*e)["model"], "ppo_teacher");
  EXPECT_EQ((*e)["value"].get<double>(), teacher.Value(obs));
  EXPECT_EQ((*e)["sensitivity"].size(), 4u);
}

TEST(DecisionExplanationTest, BadObservationsAreRejected) {
  const xrl::testing::CartPolePdPolicy pd;
  EXPECT_FALSE(ExplainDecision(pd, std::vector<float>{0, 0, 0}).ok());
  auto e = ExplainDecision(pd, std::vector<float>{0, 0, NAN, 0});
  EXPECT_NE(e.status().message().find("Pole Angle"), std::string::npos);
  EXPECT_EQ((*ExplainDecision(pd, std::vector<float>{0, 0, 0.1f, 0}))["model"], "policy");
}

}  // namespace
}  // namespace xrl::explain
