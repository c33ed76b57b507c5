#include "core/students/logistic_regression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/data/dataset_io.h"
#include "core/util/file_io.h"
#include "tests/testdata_path.h"

namespace xrl::students {
namespace {

data::Dataset Load(const std::string& env_id) {
  return *data::ReadCsv(xrl::testing::TestDataPath("reference/" + env_id + "_ppo_10k.csv"), env_id);
}

double Accuracy(const rl::Policy& p, const data::Dataset& d) {
  int correct = 0;
  for (int i = 0; i < d.size(); ++i) correct += p.Act(d.row(i)) == d.actions[i];
  return static_cast<double>(correct) / d.size();
}

class LogRegReferenceTest : public ::testing::TestWithParam<std::string> {};

// scikit-learn's lbfgs stops at its tolerance; Newton reaches the optimum, so the coefficients
// agree closely but not to the last digit, and the training accuracy within 0.5 points.
TEST_P(LogRegReferenceTest, MatchesScikitLearn) {
  const nlohmann::json ref = nlohmann::json::parse(*util::ReadFile(
      xrl::testing::TestDataPath("reference/sklearn_reference.json")))[GetParam()]["logreg"];
  const data::Dataset d = Load(GetParam());
  auto model = FitLogisticRegression(d, {});
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_NEAR(Accuracy(*model, d), ref["train_accuracy"].get<double>(), 0.005);
  const auto coef = ref["coef"][0].get<std::vector<double>>();
  ASSERT_EQ(model->coef().rows(), 1);
  for (size_t j = 0; j < coef.size(); ++j) {
    EXPECT_NEAR(model->coef()(0, j), coef[j], 0.02 * std::max(1.0, std::abs(coef[j]))) << j;
  }
  EXPECT_NEAR(model->intercept()[0], ref["intercept"][0].get<double>(), 0.02);
}

INSTANTIATE_TEST_SUITE_P(Reference, LogRegReferenceTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return p.param == "CartPole-v1" ? std::string("CartPole")
                                                           : std::string("MountainCar");
                         });

TEST(LogRegTest, AbsentClassIsNeverChosenAndHasZeroProbability) {
  const data::Dataset d = Load("MountainCar-v0");
  const LogisticRegression model = *FitLogisticRegression(d, {});
  EXPECT_EQ(model.classes(), (std::vector<int>{0, 2}));
  std::vector<double> probs(3);
  for (int i = 0; i < d.size(); i += 97) {
    EXPECT_NE(model.Act(d.row(i)), 1);
    model.ActionProbabilities(d.row(i), probs);
    EXPECT_EQ(probs[1], 0.0);
    EXPECT_NEAR(probs[0] + probs[2], 1.0, 1e-12);
  }
}

// A three-class problem exercises the multinomial path: the gradient vanishes at the solution.
TEST(LogRegTest, MultinomialFitsThreeSeparatedClasses) {
  data::Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  for (int i = 0; i < 300; ++i) {
    const int a = i % 3;
    d.obs.push_back(static_cast<float>(a - 1) + 0.3f * std::sin(i * 1.7f));
    d.obs.push_back(0.01f * std::cos(i * 0.3f));
    d.actions.push_back(a);
  }
  auto model = FitLogisticRegression(d, {.C = 1.0, .standardize = true});
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->coef().rows(), 3);
  EXPECT_GT(Accuracy(*model, d), 0.95);
  EXPECT_LT(model->iterations(), 50);
  const LogisticRegression::Contributions c = model->Explain(d.row(0));
  ASSERT_EQ(c.logits.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    double sum = c.intercepts[k];
    for (double v : c.per_feature[k]) sum += v;
    EXPECT_NEAR(sum, c.logits[k], 1e-9);
  }
}

// Issue 15: a cancelled distill went on fitting (the fit never looked at the token).
TEST(LogRegTest, StopsWhenCancelled) {
  const data::Dataset d = Load("CartPole-v1");
  util::CancelToken cancel;
  EXPECT_TRUE(FitLogisticRegression(d, {}, {}, &cancel).ok());
  cancel.Cancel();
  EXPECT_EQ(FitLogisticRegression(d, {}, {}, &cancel).status().code(),
            absl::StatusCode::kCancelled);
}

TEST(LogRegTest, JsonRoundTripPredictsIdentically) {
  const data::Dataset d = Load("CartPole-v1");
  const LogisticRegression model = *FitLogisticRegression(d, {.standardize = true});
  auto back = LogisticRegression::FromJson(nlohmann::json::parse(model.ToJson().dump()));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ToJson(), model.ToJson());
  for (int i = 0; i < d.size(); i += 13) EXPECT_EQ(back->Act(d.row(i)), model.Act(d.row(i)));
  nlohmann::json bad = model.ToJson();
  bad["version"] = 7;
  EXPECT_FALSE(LogisticRegression::FromJson(bad).ok());
}

TEST(LogRegTest, ImportanceScalesWeightsByFeatureSpread) {
  const data::Dataset d = Load("CartPole-v1");
  const LogisticRegression raw = *FitLogisticRegression(d, {});
  const std::vector<double> imp = raw.FeatureImportances();
  double total = 0;
  for (size_t j = 0; j < imp.size(); ++j) {
    EXPECT_TRUE(std::isfinite(imp[j]) && imp[j] >= 0.0) << j;
    total += imp[j];
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  // Pole angular velocity dominates the CartPole teacher's decisions (as in the trees).
  EXPECT_EQ(std::max_element(imp.begin(), imp.end()) - imp.begin(), 3);
}

TEST(LogRegTest, OptionsValidateNameTheField) {
  LogRegOptions o;
  o.C = 0;
  EXPECT_NE(o.Validate().message().find("C = 0"), std::string::npos);
  EXPECT_FALSE(ApplyJson(nlohmann::json{{"penalty", "l1"}}, &o).ok());
}

TEST(LogRegTest, OptionsJsonRoundTripGivesEqualOptions) {
  const LogRegOptions o = {.C = 0.25, .standardize = true, .max_iter = 17, .tol = 1e-8};
  LogRegOptions back;
  ASSERT_TRUE(ApplyJson(nlohmann::json::parse(ToJson(o).dump()), &back).ok());
  EXPECT_EQ(back, o);
  EXPECT_EQ(ToJson(back).dump(), R"({"C":0.25,"max_iter":17,"standardize":true,"tol":1e-08})");
}

TEST(LogRegTest, OptionsJsonErrorsNameTheKey) {
  LogRegOptions o;
  auto error = [&](const char* text) {
    return std::string(ApplyJson(nlohmann::json::parse(text), &o).message());
  };
  EXPECT_EQ(error(R"({"C": "big"})"), "C: must be a number, got \"big\"");
  EXPECT_EQ(error(R"({"max_iter": 1.5})"), "max_iter: must be an integer, got 1.5");
  EXPECT_EQ(error(R"({"max_iter": 4294967296})"),
            "max_iter: must be an integer in -2147483648..2147483647, got 4294967296");
  EXPECT_EQ(error(R"({"penalty": "l1"})"),
            "penalty: unknown key; known keys: C, standardize, max_iter, tol");
  EXPECT_EQ(o, LogRegOptions());
}

TEST(LogRegTest, ModelJsonErrorsNameTheKey) {
  const LogisticRegression model = *FitLogisticRegression(Load("CartPole-v1"), {});
  nlohmann::json j = model.ToJson();
  j.erase("iterations");  // every saved model has it
  EXPECT_EQ(LogisticRegression::FromJson(j).status().message(),
            "iterations: required key is missing");
  j = model.ToJson();
  j["coef"][0][2] = "x";
  EXPECT_EQ(LogisticRegression::FromJson(j).status().message(),
            "coef[0][2]: must be a number, got \"x\"");
  j = model.ToJson();
  j["version"] = "1";  // once an exception from nlohmann's value()
  EXPECT_EQ(LogisticRegression::FromJson(j).status().message(),
            "version: must be an integer, got \"1\"");
  j = model.ToJson();
  j["classes"] = {1, 0};
  EXPECT_FALSE(LogisticRegression::FromJson(j).ok());
}

// A model saved by an earlier build still loads.
TEST(LogRegTest, LoadsAModelSavedBefore) {
  const auto model = LogisticRegression::FromJson(nlohmann::json::parse(R"({
      "format": "xrl.logistic_regression", "version": 1, "env_id": "CartPole-v1", "obs_dim": 4,
      "num_actions": 2, "classes": [0, 1], "coef": [[0.0, 0.0, 1.0, 2.0]], "intercept": [0.5],
      "mean": [], "scale": [], "feature_std": [1.0, 1.0, 0.1, 0.5], "iterations": 9})"));
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->Act(std::vector<float>{0, 0, 0, 0}), 1);
  EXPECT_EQ(model->Act(std::vector<float>{0, 0, 0, -1}), 0);
  EXPECT_EQ(model->iterations(), 9);
}

TEST(LogRegTest, WeightsMustBeFiniteAndNonNegative) {
  const data::Dataset d = Load("CartPole-v1");
  std::vector<double> w(d.size(), 1.0);
  w[123] = -1.0;
  absl::StatusOr<LogisticRegression> bad = FitLogisticRegression(d, {}, w);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("row 123"), std::string::npos) << bad.status();
  w[123] = std::nan("");
  EXPECT_NE(FitLogisticRegression(d, {}, w).status().message().find("row 123"), std::string::npos);
  w[123] = INFINITY;
  EXPECT_FALSE(FitLogisticRegression(d, {}, w).ok());
  w[123] = 0.0;  // zero is allowed
  EXPECT_TRUE(FitLogisticRegression(d, {}, w).ok());
  w.pop_back();
  EXPECT_FALSE(FitLogisticRegression(d, {}, w).ok());
}

}  // namespace
}  // namespace xrl::students
