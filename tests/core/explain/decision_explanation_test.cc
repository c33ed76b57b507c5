#include "core/explain/decision_explanation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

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

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.insert(key);
  return keys;
}

const std::set<std::string> kCommonKeys = {"env_id", "model",       "observation",
                                           "action", "action_name", "probabilities"};

std::set<std::string> CommonKeysAnd(std::set<std::string> extra) {
  extra.insert(kCommonKeys.begin(), kCommonKeys.end());
  return extra;
}

TEST(DecisionExplanationTest, TreePathListsConditionsWithObservedValues) {
  students::CartOptions options;
  options.max_depth = 3;
  const students::DecisionTree tree = *students::FitCart(CartPoleData(), options);
  const std::vector<float> obs = {0.0f, 0.0f, 0.0f, 0.31f};
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(tree, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->env_id, "CartPole-v1");
  EXPECT_EQ(e->model, "decision_tree");
  EXPECT_EQ(e->action, tree.Act(obs));
  EXPECT_EQ(e->action_name, "Push cart to the right");
  ASSERT_TRUE(e->tree.has_value());
  EXPECT_FALSE(e->logreg.has_value());
  EXPECT_FALSE(e->teacher.has_value());
  ASSERT_EQ(e->observation.size(), 4u);
  EXPECT_EQ(e->observation[3].feature, 3);
  EXPECT_EQ(e->observation[3].name, "Pole Angular Velocity");
  EXPECT_EQ(e->observation[3].value, static_cast<double>(0.31f));
  std::vector<double> probs(2);
  tree.ActionProbabilities(obs, probs);
  EXPECT_EQ(e->probabilities, probs);

  const TreeDecision& t = *e->tree;
  ASSERT_EQ(t.path.size(), 3u);
  EXPECT_EQ(t.path[0].node, 0);
  EXPECT_EQ(t.path[0].name, "Pole Angular Velocity");
  EXPECT_FALSE(t.path[0].went_left);
  EXPECT_EQ(t.path[0].threshold, tree.nodes()[0].threshold);
  EXPECT_EQ(t.path[0].text,
            absl::StrFormat("Pole Angular Velocity = 0.31 > %.6g", tree.nodes()[0].threshold));
  EXPECT_EQ(t.path[0].text.substr(0, 34), "Pole Angular Velocity = 0.31 > -0.");
  // Every step is the tree's own test of the observation, and the steps follow the tree's path.
  const std::vector<int> nodes = tree.Path(obs);
  for (size_t k = 0; k < t.path.size(); ++k) {
    const PathStep& step = t.path[k];
    EXPECT_EQ(step.node, nodes[k]);
    EXPECT_EQ(step.feature, tree.nodes()[step.node].feature);
    EXPECT_EQ(step.value, static_cast<double>(obs[step.feature]));
    EXPECT_EQ(step.went_left, step.value <= step.threshold);
  }
  EXPECT_EQ(t.leaf_node, tree.Leaf(obs));
  EXPECT_EQ(t.leaf_samples, tree.nodes()[t.leaf_node].samples);
  EXPECT_EQ(t.leaf_value, tree.nodes()[t.leaf_node].value);
}

TEST(DecisionExplanationTest, LogisticContributionsSumToLogits) {
  students::LogRegOptions options;
  options.standardize = true;
  const students::LogisticRegression model =
      *students::FitLogisticRegression(CartPoleData(), options);
  const std::vector<float> obs = {0.1f, -0.2f, 0.03f, 0.4f};
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(model, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->model, "logistic_regression");
  ASSERT_TRUE(e->logreg.has_value());
  EXPECT_FALSE(e->tree.has_value() || e->teacher.has_value());
  EXPECT_TRUE(e->logreg->standardized);
  ASSERT_EQ(e->logreg->contributions.size(), 2u);
  for (const ClassContribution& c : e->logreg->contributions) {
    double sum = c.intercept;
    ASSERT_EQ(c.features.size(), 4u);
    for (const FeatureContribution& f : c.features) sum += f.contribution;
    EXPECT_NEAR(sum, c.logit, 1e-12);
  }
  EXPECT_EQ(e->logreg->contributions[1].action, 1);
  EXPECT_EQ(e->logreg->contributions[1].action_name, "Push cart to the right");
  EXPECT_EQ(e->logreg->contributions[1].features[2].name, "Pole Angle");
  // The binary model's lower class is the reference: logit 0, no contributions.
  EXPECT_EQ(e->logreg->contributions[0].logit, 0.0);
}

TEST(DecisionExplanationTest, TeacherReportsValueAndSensitivity) {
  rl::PpoConfig c = *rl::PpoPreset("CartPole-v1");
  c.total_timesteps = 2048;
  const rl::PpoTeacher teacher = rl::TrainPpo(c)->teacher;
  const std::vector<float> obs = {0.0f, 0.1f, 0.02f, -0.3f};
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(teacher, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->model, "ppo_teacher");
  ASSERT_TRUE(e->teacher.has_value());
  EXPECT_FALSE(e->tree.has_value() || e->logreg.has_value());
  EXPECT_EQ(e->teacher->value, teacher.Value(obs));
  ASSERT_EQ(e->teacher->sensitivity.size(), 4u);
  // Feature 3 by hand: the central difference with step 1e-3 * max(1, |x|) in float32, of the
  // log-softmax of the logits in double.
  const float h = 1e-3f;
  std::vector<float> probe = obs;
  std::vector<double> z(2);
  auto log_p = [&](const std::vector<double>& l) {
    const double mx = std::max(l[0], l[1]);
    return l[e->action] - mx - std::log(std::exp(l[0] - mx) + std::exp(l[1] - mx));
  };
  probe[3] = obs[3] + h;
  ASSERT_TRUE(teacher.ActionLogits(probe, z));
  const double up = log_p(z);
  probe[3] = obs[3] - h;
  teacher.ActionLogits(probe, z);
  const double down = log_p(z);
  EXPECT_NEAR(e->teacher->sensitivity[3].d_log_prob, (up - down) / (2.0 * h), 1e-12);
  EXPECT_EQ(e->teacher->sensitivity[3].name, "Pole Angular Velocity");
  teacher.ActionLogits(obs, z);
  ASSERT_TRUE(e->teacher->margin.has_value());
  EXPECT_DOUBLE_EQ(*e->teacher->margin, z[e->action] - z[1 - e->action]);
}

// A linear actor, logits (0, 20 + w.x): action 1 is near-certain (p(0) ~ 2e-9). Its sensitivities
// are d log p(1) / dx_j = w_j * sigmoid(-(20 + w.x)), about 1e-9 * w_j; float32 probabilities
// round p(1) to 1 and gave 0 or +-5.96e-05 (one float32 ulp below 1 over the step) instead.
TEST(DecisionExplanationTest, NearCertainTeacherSensitivitiesAreMeaningful) {
  rl::PpoConfig c = *rl::PpoPreset("CartPole-v1");
  nn::Mlp actor(4, {}, 2);
  nn::Mlp critic(4, {}, 1);
  const std::vector<double> w = {0.5, -1.0, 2.0, 0.0};
  actor.params().setZero();
  critic.params().setZero();
  // params: W (2 x 4, column-major), then b (2).
  for (int j = 0; j < 4; ++j) actor.params()(j * 2 + 1) = static_cast<float>(w[j]);
  actor.params()(9) = 20.0f;
  const rl::PpoTeacher teacher(c, std::move(actor), std::move(critic), std::nullopt);
  const std::vector<float> obs = {0.1f, -0.2f, 0.05f, 0.3f};
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(teacher, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  ASSERT_EQ(e->action, 1);
  double d = 20.0;
  for (int j = 0; j < 4; ++j) d += w[j] * obs[j];
  const double sig = 1.0 / (1.0 + std::exp(d));
  for (int j = 0; j < 3; ++j) {
    const FeatureSensitivity& s = e->teacher->sensitivity[j];
    EXPECT_NEAR(s.d_log_prob, w[j] * sig, 1e-3 * std::abs(w[j] * sig)) << j;
    EXPECT_FALSE(s.below_resolution) << j << ": resolution " << s.resolution;
  }
  // The feature the actor ignores: 0 up to rounding, and said to be below the resolution.
  EXPECT_LE(std::abs(e->teacher->sensitivity[3].d_log_prob), 1e-15);
  EXPECT_TRUE(e->teacher->sensitivity[3].below_resolution);
  EXPECT_NEAR(*e->teacher->margin, d, 1e-5);
}

TEST(DecisionExplanationTest, OtherPoliciesGetOnlyTheCommonPart) {
  const xrl::testing::CartPolePdPolicy pd;
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(pd, std::vector<float>{0, 0, 0.1f, 0});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->model, "policy");
  EXPECT_FALSE(e->tree.has_value() || e->logreg.has_value() || e->teacher.has_value());
  EXPECT_EQ(e->probabilities, (std::vector<double>{0.0, 1.0}));
}

TEST(DecisionExplanationTest, BadObservationsAreRejected) {
  const xrl::testing::CartPolePdPolicy pd;
  EXPECT_EQ(ExplainDecision(pd, std::vector<float>{0, 0, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  absl::StatusOr<DecisionExplanation> e = ExplainDecision(pd, std::vector<float>{0, 0, NAN, 0});
  EXPECT_EQ(e.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(e.status().message().find("Pole Angle"), std::string::npos);
}

// The JSON form is the one ExplainDecision returned before it was typed, byte for byte (this text
// was produced by that version).
TEST(DecisionExplanationTest, TreeJsonIsTheDocumentedForm) {
  students::CartOptions options;
  options.max_depth = 3;
  const students::DecisionTree tree = *students::FitCart(CartPoleData(), options);
  const nlohmann::json j = ToJson(*ExplainDecision(tree, std::vector<float>{0, 0, 0, 0.31f}));
  EXPECT_EQ(Keys(j), CommonKeysAnd({"path", "leaf"}));
  EXPECT_EQ(
      j.dump(),
      R"({"action":1,"action_name":"Push cart to the right","env_id":"CartPole-v1","leaf":{"node":14,"samples":2579,"value":[7.0,2572.0]},"model":"decision_tree","observation":[{"feature":0,"name":"Cart Position","value":0.0},{"feature":1,"name":"Cart Velocity","value":0.0},{"feature":2,"name":"Pole Angle","value":0.0},{"feature":3,"name":"Pole Angular Velocity","value":0.3100000023841858}],"path":[{"feature":3,"name":"Pole Angular Velocity","node":0,"op":">","text":"Pole Angular Velocity = 0.31 > -0.0120769","threshold":-0.012076909188181162,"value":0.3100000023841858},{"feature":3,"name":"Pole Angular Velocity","node":8,"op":">","text":"Pole Angular Velocity = 0.31 > 0.0969914","threshold":0.09699135273694992,"value":0.3100000023841858},{"feature":3,"name":"Pole Angular Velocity","node":12,"op":">","text":"Pole Angular Velocity = 0.31 > 0.136693","threshold":0.13669274002313614,"value":0.3100000023841858}],"probabilities":[0.002714230321830167,0.9972857696781698]})");
  EXPECT_EQ(Keys(j["path"][0]),
            (std::set<std::string>{"node", "feature", "name", "value", "threshold", "op", "text"}));
  EXPECT_EQ(Keys(j["leaf"]), (std::set<std::string>{"node", "samples", "value"}));
}

TEST(DecisionExplanationTest, LogisticAndTeacherJsonHaveTheDocumentedKeys) {
  const students::LogisticRegression model = *students::FitLogisticRegression(CartPoleData(), {});
  const std::vector<float> obs = {0.1f, -0.2f, 0.03f, 0.4f};
  const DecisionExplanation e = *ExplainDecision(model, obs);
  const nlohmann::json j = ToJson(e);
  EXPECT_EQ(Keys(j), CommonKeysAnd({"contributions", "standardized"}));
  EXPECT_EQ(j["standardized"], false);
  const nlohmann::json& c = j["contributions"][1];
  EXPECT_EQ(Keys(c),
            (std::set<std::string>{"action", "action_name", "logit", "intercept", "features"}));
  EXPECT_EQ(Keys(c["features"][0]), (std::set<std::string>{"feature", "name", "contribution"}));
  EXPECT_EQ(c["logit"].get<double>(), e.logreg->contributions[1].logit);
  EXPECT_EQ(Keys(j["observation"][0]), (std::set<std::string>{"feature", "name", "value"}));

  DecisionExplanation t;
  t.model = "ppo_teacher";
  t.teacher = TeacherDecision{0.5, {{2, "Pole Angle", -1.25, 0.5, false}}, 3.0};
  const nlohmann::json tj = ToJson(t);
  EXPECT_EQ(Keys(tj), CommonKeysAnd({"value", "margin", "sensitivity"}));
  EXPECT_EQ(tj["sensitivity"][0], (nlohmann::json{{"feature", 2},
                                                  {"name", "Pole Angle"},
                                                  {"d_log_prob", -1.25},
                                                  {"resolution", 0.5},
                                                  {"below_resolution", false}}));
  EXPECT_EQ(tj["margin"], 3.0);
  t.teacher->value.reset();
  EXPECT_TRUE(ToJson(t)["value"].is_null());

  const xrl::testing::CartPolePdPolicy pd;
  EXPECT_EQ(Keys(ToJson(*ExplainDecision(pd, obs))), kCommonKeys);
}

}  // namespace
}  // namespace xrl::explain
