#include "core/explain/counterfactual.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/envs/registry.h"
#include "core/random/pcg64.h"
#include "core/students/cart.h"
#include "tests/env_param_name.h"
#include "tests/fake_policies.h"

namespace xrl::explain {
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();

students::TreeNode Split(int feature, double threshold, int left, int right) {
  students::TreeNode n;
  n.feature = feature;
  n.threshold = threshold;
  n.left = left;
  n.right = right;
  return n;
}

students::TreeNode Leaf(int action, int num_actions) {
  students::TreeNode n;
  n.action = action;
  n.value.assign(num_actions, 0.0);
  n.value[action] = 1.0;
  n.samples = 1;
  n.weighted_samples = 1.0;
  return n;
}

// The largest float32 <= t and the smallest float32 > t: the two sides of a split at t.
float AtOrBelow(double t) {
  const float f = static_cast<float>(t);
  return static_cast<double>(f) <= t ? f : std::nextafter(f, -kInfF);
}
float Above(double t) {
  const float f = static_cast<float>(t);
  return static_cast<double>(f) > t ? f : std::nextafter(f, kInfF);
}

const envs::EnvSpec& Spec(const std::string& id) { return **envs::FindEnv(id); }

bool InSpace(const envs::EnvSpec& spec, int j, float v) {
  return spec.observation_space.low[j] <= v && v <= spec.observation_space.high[j];
}

// A finite sampling interval per feature: the space's bounds, or [-3, 3] where unbounded.
std::pair<double, double> SampleRange(const envs::EnvSpec& spec, int j) {
  const float low = spec.observation_space.low[j];
  const float high = spec.observation_space.high[j];
  return {std::isfinite(low) ? low : -3.0, std::isfinite(high) ? high : 3.0};
}

std::vector<float> RandomObs(const envs::EnvSpec& spec, random::Pcg64& rng) {
  std::vector<float> x(spec.obs_dim());
  for (int j = 0; j < spec.obs_dim(); ++j) {
    const auto [lo, hi] = SampleRange(spec, j);
    x[j] = static_cast<float>(rng.Uniform(lo, hi));
  }
  return x;
}

// Rows in the space labelled by a noisy random linear rule (so trees and linear models both
// find structure), over `classes` of the environment's actions.
data::Dataset RandomData(const envs::EnvSpec& spec, int n, int classes, uint64_t seed) {
  random::Pcg64 rng(seed);
  data::Dataset d;
  d.env_id = spec.id;
  d.obs_dim = spec.obs_dim();
  d.num_actions = spec.num_actions();
  std::vector<std::vector<double>> w(classes, std::vector<double>(d.obs_dim));
  for (auto& row : w) {
    for (int j = 0; j < d.obs_dim; ++j) {
      const auto [lo, hi] = SampleRange(spec, j);
      row[j] = rng.Uniform(-1.0, 1.0) / (hi - lo);
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::vector<float> x = RandomObs(spec, rng);
    int best = 0;
    double best_score = -1e300;
    for (int c = 0; c < classes; ++c) {
      double score = rng.Uniform(0.0, 0.3);
      for (int j = 0; j < d.obs_dim; ++j) score += w[c][j] * x[j];
      if (score > best_score) best_score = score, best = c;
    }
    d.obs.insert(d.obs.end(), x.begin(), x.end());
    d.actions.push_back(best);
  }
  return d;
}

std::vector<double> RandomStd(const envs::EnvSpec& spec, random::Pcg64& rng) {
  std::vector<double> s(spec.obs_dim());
  for (int j = 0; j < spec.obs_dim(); ++j) {
    const auto [lo, hi] = SampleRange(spec, j);
    s[j] = rng.Uniform(0.05, 0.5) * (hi - lo);
  }
  return s;
}

const Counterfactual* ForFeature(const Counterfactuals& c, int j) {
  for (const Counterfactual& f : c.per_feature) {
    if (f.feature == j) return &f;
  }
  return nullptr;
}

void ExpectSortedBySmallestChange(const Counterfactuals& c) {
  for (size_t k = 1; k < c.per_feature.size(); ++k) {
    EXPECT_LE(c.per_feature[k - 1].scaled_change, c.per_feature[k].scaled_change);
  }
}

// ---- Trees: known answers ----

// Pole Angular Velocity <= 0.1 -> left; else Pole Angle <= -0.05 -> left; else right.
students::DecisionTree CartPoleTree() {
  return students::DecisionTree(
      "CartPole-v1", 4, 2,
      {Split(3, 0.1, 1, 2), Leaf(0, 2), Split(2, -0.05, 3, 4), Leaf(0, 2), Leaf(1, 2)});
}

TEST(TreeCounterfactualTest, KnownTreeGivesValuesJustAcrossEachThreshold) {
  const students::DecisionTree tree = CartPoleTree();
  const std::vector<float> obs = {0.0f, 0.0f, 0.02f, 0.31f};
  const std::vector<double> std_dev = {1.0, 1.0, 0.1, 0.5};
  absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, obs, std_dev);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->action, 1);
  EXPECT_EQ(c->action_name, "Push cart to the right");
  EXPECT_EQ(c->feature_std, std_dev);
  ASSERT_EQ(c->per_feature.size(), 2u);
  // Pole Angle must fall to the largest float32 <= -0.05.
  const Counterfactual* angle = ForFeature(*c, 2);
  ASSERT_NE(angle, nullptr);
  EXPECT_EQ(angle->name, "Pole Angle");
  EXPECT_EQ(angle->value, static_cast<double>(AtOrBelow(-0.05)));
  EXPECT_LE(angle->value, -0.05);
  EXPECT_EQ(angle->change, angle->value - static_cast<double>(0.02f));
  EXPECT_DOUBLE_EQ(angle->scaled_change, -angle->change / 0.1);
  EXPECT_EQ(angle->action, 0);
  EXPECT_EQ(angle->action_name, "Push cart to the left");
  // Pole Angular Velocity must fall to the largest float32 <= 0.1.
  const Counterfactual* velocity = ForFeature(*c, 3);
  ASSERT_NE(velocity, nullptr);
  EXPECT_EQ(velocity->value, static_cast<double>(AtOrBelow(0.1)));
  EXPECT_EQ(velocity->action, 0);
}

TEST(TreeCounterfactualTest, KnownTreeOrdersFeaturesAndFindsTheNearestBox) {
  const students::DecisionTree tree = CartPoleTree();
  const std::vector<float> obs = {0.0f, 0.0f, 0.02f, 0.31f};
  // Scaled: Pole Angle (0.02 -> -0.05) 0.07 / 0.1 = 0.7; Pole Angular Velocity (0.31 -> 0.1)
  // 0.21 / 0.5 = 0.42.
  absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, obs, {{1.0, 1.0, 0.1, 0.5}});
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->per_feature.size(), 2u);
  const Counterfactual& first = c->per_feature[0];
  const Counterfactual& second = c->per_feature[1];
  EXPECT_EQ(first.feature, 3);
  EXPECT_EQ(first.value, static_cast<double>(AtOrBelow(0.1)));
  EXPECT_NEAR(first.scaled_change, 0.42, 1e-6);
  EXPECT_EQ(second.feature, 2);
  EXPECT_NEAR(second.scaled_change, 0.7, 1e-6);
  ASSERT_TRUE(c->nearest.has_value());
  const NearestCounterfactual& n = *c->nearest;
  EXPECT_EQ(n.action, 0);
  EXPECT_NEAR(n.distance, 0.42, 1e-6);
  EXPECT_EQ(n.observation, (std::vector<float>{0.0f, 0.0f, 0.02f, AtOrBelow(0.1)}));
  ASSERT_EQ(n.changes.size(), 1u);
  EXPECT_EQ(n.changes[0].feature, 3);
}

TEST(TreeCounterfactualTest, GoingRightGivesTheSmallestFloatAboveTheThreshold) {
  const students::DecisionTree tree = CartPoleTree();
  const std::vector<float> obs = {0.0f, 0.0f, -0.3f, 0.31f};  // leaf 3, action 0
  absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, obs);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->action, 0);
  EXPECT_EQ(c->feature_std, (std::vector<double>{1, 1, 1, 1}));
  ASSERT_EQ(c->per_feature.size(), 1u);
  EXPECT_EQ(c->per_feature[0].feature, 2);
  EXPECT_EQ(c->per_feature[0].value, static_cast<double>(Above(-0.05)));
  EXPECT_GT(c->per_feature[0].value, -0.05);
  EXPECT_EQ(c->per_feature[0].action, 1);
}

TEST(TreeCounterfactualTest, ValuesOutsideTheObservationSpaceAreNotOffered) {
  // MountainCar: Position <= -1.5 (below the space's -1.2) -> action 0; else Velocity <= 0 -> 1,
  // else 2.
  const students::DecisionTree tree(
      "MountainCar-v0", 2, 3,
      {Split(0, -1.5, 1, 2), Leaf(0, 3), Split(1, 0.0, 3, 4), Leaf(1, 3), Leaf(2, 3)});
  absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, {{0.0f, 0.05f}});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->action, 2);
  ASSERT_EQ(c->per_feature.size(), 1u);
  EXPECT_EQ(c->per_feature[0].feature, 1);
  EXPECT_EQ(c->per_feature[0].value, 0.0);
  EXPECT_EQ(c->per_feature[0].action, 1);
  ASSERT_TRUE(c->nearest.has_value());
  EXPECT_EQ(c->nearest->action, 1);
}

TEST(TreeCounterfactualTest, ASingleActionTreeHasNone) {
  const students::DecisionTree tree("CartPole-v1", 4, 2,
                                    {Split(0, 0.0, 1, 2), Leaf(1, 2), Leaf(1, 2)});
  absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, {{0.1f, 0.f, 0.f, 0.f}});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(c->per_feature.empty());
  EXPECT_FALSE(c->nearest.has_value());
}

TEST(TreeCounterfactualTest, ZeroStdCountsInRawUnits) {
  const students::DecisionTree tree = CartPoleTree();
  absl::StatusOr<Counterfactuals> c =
      TreeCounterfactuals(tree, {{0.f, 0.f, 0.02f, 0.31f}}, {{1.0, 1.0, 0.0, 2.0}});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->feature_std, (std::vector<double>{1.0, 1.0, 1.0, 2.0}));
  const Counterfactual* angle = ForFeature(*c, 2);
  ASSERT_NE(angle, nullptr);
  EXPECT_EQ(angle->scaled_change, std::abs(angle->change));
}

// ---- Input errors ----

TEST(CounterfactualInputTest, BadObservationsAndScalesAreInvalidArguments) {
  const students::DecisionTree tree = CartPoleTree();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    std::vector<float> obs;
    std::vector<double> std_dev;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{0.f, 0.f, 0.f}, {}, "observation has 3 values; CartPole-v1 needs 4"},
      {{0.f, nan, 0.f, 0.f}, {}, "observation[1] (Cart Velocity) is not finite"},
      {{0.f, 0.f, 0.f, kInfF}, {}, "observation[3] (Pole Angular Velocity) is not finite"},
      {{0.f, 0.f, 0.f, 0.f}, {1.0, 1.0}, "feature_std has 2 values; CartPole-v1 needs 4"},
      {{0.f, 0.f, 0.f, 0.f}, {1.0, -1.0, 1.0, 1.0}, "feature_std[1] (Cart Velocity) = -1"},
      {{0.f, 0.f, 0.f, 0.f}, {1.0, 1.0, std::nan(""), 1.0}, "feature_std[2] (Pole Angle)"},
  };
  for (const Case& k : cases) {
    absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, k.obs, k.std_dev);
    ASSERT_FALSE(c.ok()) << k.message;
    EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(c.status().message().find(k.message), std::string::npos) << c.status();
  }
}

TEST(CounterfactualInputTest, OtherPoliciesAreUnimplemented) {
  const testing::CartPolePdPolicy policy;
  absl::StatusOr<Counterfactuals> c = FindCounterfactuals(policy, {{0.f, 0.f, 0.f, 0.f}});
  EXPECT_EQ(c.status().code(), absl::StatusCode::kUnimplemented);
  absl::StatusOr<Counterfactuals> tree = FindCounterfactuals(CartPoleTree(), {{0, 0, 0, 0.31f}});
  ASSERT_TRUE(tree.ok()) << tree.status();
  EXPECT_EQ(tree->action, 1);
}

TEST(FeatureStdTest, IsThePopulationStandardDeviation) {
  data::Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  d.obs = {1.f, 5.f, 3.f, 5.f};
  d.actions = {0, 1};
  EXPECT_EQ(d.FeatureStd(), (std::vector<double>{1.0, 0.0}));
  d.obs.clear();
  d.actions.clear();
  EXPECT_EQ(d.FeatureStd(), (std::vector<double>{0.0, 0.0}));
}

// ---- Trees: brute force ----

// Every float32 value of feature j at which the action along j can change: both sides of every
// threshold on j, the space's finite bounds, and a grid for good measure.
std::vector<float> Candidates(const students::DecisionTree& tree, const envs::EnvSpec& spec,
                              int j) {
  std::vector<float> out;
  for (const students::TreeNode& n : tree.nodes()) {
    if (n.is_leaf() || n.feature != j) continue;
    out.push_back(AtOrBelow(n.threshold));
    out.push_back(Above(n.threshold));
  }
  const float low = spec.observation_space.low[j];
  const float high = spec.observation_space.high[j];
  if (std::isfinite(low)) out.push_back(low);
  if (std::isfinite(high)) out.push_back(high);
  const auto [lo, hi] = SampleRange(spec, j);
  for (int g = 0; g <= 50; ++g) out.push_back(static_cast<float>(lo + (hi - lo) * g / 50.0));
  return out;
}

void CheckTreeFeature(const students::DecisionTree& tree, const envs::EnvSpec& spec,
                      const std::vector<float>& obs, int j, const Counterfactual* found) {
  const int current = tree.Act(obs);
  std::vector<float> probe = obs;
  std::optional<float> truth;
  for (const float v : Candidates(tree, spec, j)) {
    if (v == obs[j] || !InSpace(spec, j, v)) continue;
    probe[j] = v;
    if (tree.Act(probe) == current) continue;
    const double d = std::abs(static_cast<double>(v) - obs[j]);
    const double best = truth ? std::abs(static_cast<double>(*truth) - obs[j]) : 1e300;
    if (d < best || (d == best && v < *truth)) truth = v;
  }
  if (!truth.has_value()) {
    EXPECT_EQ(found, nullptr) << "feature " << j;
    return;
  }
  ASSERT_NE(found, nullptr) << "feature " << j << " flips at " << *truth;
  EXPECT_EQ(found->value, static_cast<double>(*truth)) << "feature " << j;
  probe[j] = static_cast<float>(found->value);
  EXPECT_NE(tree.Act(probe), current);
  EXPECT_EQ(tree.Act(probe), found->action);
  // One float32 step back towards the observation keeps the action (or is the observation).
  probe[j] = std::nextafter(static_cast<float>(found->value), obs[j]);
  if (probe[j] != obs[j] && InSpace(spec, j, probe[j])) {
    EXPECT_EQ(tree.Act(probe), current);
  }
}

void CheckNearest(const rl::Policy& policy, const envs::EnvSpec& spec,
                  const std::vector<float>& obs, const Counterfactuals& c, double tolerance) {
  if (!c.nearest.has_value()) {
    EXPECT_TRUE(c.per_feature.empty());
    return;
  }
  const NearestCounterfactual& n = *c.nearest;
  ASSERT_EQ(n.observation.size(), obs.size());
  EXPECT_NE(policy.Act(n.observation), c.action);
  EXPECT_EQ(policy.Act(n.observation), n.action);
  double distance = 0.0;
  size_t changed = 0;
  for (size_t j = 0; j < obs.size(); ++j) {
    if (n.observation[j] == obs[j]) continue;
    ++changed;
    EXPECT_TRUE(InSpace(spec, static_cast<int>(j), n.observation[j])) << j;
    distance = std::max(
        distance, std::abs(static_cast<double>(n.observation[j]) - obs[j]) / c.feature_std[j]);
  }
  EXPECT_EQ(n.changes.size(), changed);
  EXPECT_DOUBLE_EQ(n.distance, distance);
  for (const Counterfactual& f : c.per_feature) {
    EXPECT_LE(n.distance, f.scaled_change * (1 + tolerance) + 1e-12);
  }
}

// Points of the scaled L-inf ball slightly inside the nearest distance, corners included, keep
// the action.
void CheckNothingNearer(const rl::Policy& policy, const envs::EnvSpec& spec,
                        const std::vector<float>& obs, const Counterfactuals& c,
                        random::Pcg64& rng) {
  if (!c.nearest.has_value()) return;
  const double r = c.nearest->distance * 0.999;
  std::vector<float> probe = obs;
  for (int k = 0; k < 200; ++k) {
    for (size_t j = 0; j < obs.size(); ++j) {
      const double u = rng.NextDouble();
      const double step = u < 0.35 ? -1.0 : (u < 0.7 ? 1.0 : rng.Uniform(-1.0, 1.0));
      float v = static_cast<float>(obs[j] + step * r * c.feature_std[j]);
      // Round inwards so the probe stays within r.
      if (std::abs(static_cast<double>(v) - obs[j]) > r * c.feature_std[j]) {
        v = std::nextafter(v, obs[j]);
      }
      probe[j] = InSpace(spec, static_cast<int>(j), v) ? v : obs[j];
    }
    EXPECT_EQ(policy.Act(probe), c.action);
  }
}

class TreeBruteForceTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TreeBruteForceTest, MatchesExhaustiveSearchOnRandomTrees) {
  const envs::EnvSpec& spec = Spec(GetParam());
  random::Pcg64 rng(7);
  for (int depth = 1; depth <= 5; ++depth) {
    const data::Dataset d = RandomData(spec, 400, spec.num_actions(), 100 + depth);
    students::CartOptions options;
    options.max_depth = depth;
    const students::DecisionTree tree = *students::FitCart(d, options);
    const std::vector<double> std_dev = RandomStd(spec, rng);
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<float> obs = RandomObs(spec, rng);
      // Some observations sit exactly on a side of a split, some outside the space.
      const students::TreeNode& node =
          tree.nodes()[static_cast<size_t>(rng.NextUint64() % tree.nodes().size())];
      if (trial % 3 == 0 && !node.is_leaf()) {
        obs[node.feature] = trial % 2 ? AtOrBelow(node.threshold) : Above(node.threshold);
      }
      if (trial % 7 == 0) {
        const int j = static_cast<int>(rng.NextUint64() % obs.size());
        if (std::isfinite(spec.observation_space.high[j])) {
          obs[j] = spec.observation_space.high[j] * 1.1f;
        }
      }
      absl::StatusOr<Counterfactuals> c = TreeCounterfactuals(tree, obs, std_dev);
      ASSERT_TRUE(c.ok()) << c.status();
      EXPECT_EQ(c->action, tree.Act(obs));
      ExpectSortedBySmallestChange(*c);
      for (int j = 0; j < spec.obs_dim(); ++j)
        CheckTreeFeature(tree, spec, obs, j, ForFeature(*c, j));
      CheckNearest(tree, spec, obs, *c, 0.0);
      CheckNothingNearer(tree, spec, obs, *c, rng);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Envs, TreeBruteForceTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0", "Acrobot-v1"),
                         testing::EnvParamName);

// ---- Logistic regression ----

students::LogisticRegression Binary(std::vector<double> coef, double intercept) {
  nlohmann::json j = {{"format", "xrl.logistic_regression"},
                      {"version", 1},
                      {"env_id", "MountainCar-v0"},
                      {"obs_dim", 2},
                      {"num_actions", 3},
                      {"classes", {0, 2}},
                      {"coef", {coef}},
                      {"intercept", {intercept}},
                      {"mean", nlohmann::json::array()},
                      {"scale", nlohmann::json::array()},
                      {"feature_std", {1.0, 1.0}},
                      {"iterations", 1}};
  return *students::LogisticRegression::FromJson(j);
}

TEST(LinearCounterfactualTest, BinaryModelKnownAnswers) {
  // z = 1 + 10 * position + 100 * velocity = 3 at (0.1, 0.01): class 2.
  const students::LogisticRegression model = Binary({10.0, 100.0}, 1.0);
  const std::vector<float> obs = {0.1f, 0.01f};
  absl::StatusOr<Counterfactuals> c = LinearCounterfactuals(model, obs, {{0.5, 0.02}});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->action, 2);
  ASSERT_EQ(c->per_feature.size(), 2u);
  // Position to -0.2 (0.3 / 0.5 = 0.6 scaled), velocity to -0.02 (0.03 / 0.02 = 1.5).
  EXPECT_EQ(c->per_feature[0].feature, 0);
  EXPECT_NEAR(c->per_feature[0].value, -0.2, 1e-6);
  EXPECT_NEAR(c->per_feature[0].scaled_change, 0.6, 1e-5);
  EXPECT_EQ(c->per_feature[0].action, 0);
  EXPECT_EQ(c->per_feature[0].action_name, "Accelerate to the left");
  EXPECT_EQ(c->per_feature[1].feature, 1);
  EXPECT_NEAR(c->per_feature[1].value, -0.02, 1e-7);
  EXPECT_NEAR(c->per_feature[1].scaled_change, 1.5, 1e-5);
  // Nearest: 3 / (10 * 0.5 + 100 * 0.02) = 3 / 7, both features moving.
  ASSERT_TRUE(c->nearest.has_value());
  EXPECT_NEAR(c->nearest->distance, 3.0 / 7.0, 1e-6);
  EXPECT_NEAR(c->nearest->observation[0], 0.1 - 0.5 * 3.0 / 7.0, 1e-6);
  EXPECT_NEAR(c->nearest->observation[1], 0.01 - 0.02 * 3.0 / 7.0, 1e-7);
  EXPECT_EQ(c->nearest->action, 0);
  EXPECT_EQ(model.Act(c->nearest->observation), 0);
}

TEST(LinearCounterfactualTest, ObservationBoundsStopFeaturesAndHideCrossings) {
  // z = position + 100 * velocity = 2.5 at (0.5, 0.02); position would need -2.0 < -1.2.
  const students::LogisticRegression model = Binary({1.0, 100.0}, 0.0);
  const std::vector<float> obs = {0.5f, 0.02f};
  absl::StatusOr<Counterfactuals> c = LinearCounterfactuals(model, obs, {{1.0, 0.001}});
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->per_feature.size(), 1u);
  EXPECT_EQ(c->per_feature[0].feature, 1);
  EXPECT_NEAR(c->per_feature[0].value, -0.005, 1e-7);
  // Position stops at -1.2 (1.7 scaled); velocity covers the rest: 0.02 - 8 * 0.001 = 0.012.
  ASSERT_TRUE(c->nearest.has_value());
  EXPECT_EQ(c->nearest->observation[0], -1.2f);
  EXPECT_NEAR(c->nearest->observation[1], 0.012, 1e-7);
  EXPECT_NEAR(c->nearest->distance, 8.0, 1e-4);
}

TEST(LinearCounterfactualTest, ZeroWeightFeaturesAreAbsent) {
  const students::LogisticRegression model = Binary({0.0, 100.0}, 0.0);
  absl::StatusOr<Counterfactuals> c = LinearCounterfactuals(model, {{0.1f, 0.01f}});
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->per_feature.size(), 1u);
  EXPECT_EQ(c->per_feature[0].feature, 1);
  ASSERT_TRUE(c->nearest.has_value());
  EXPECT_EQ(c->nearest->observation[0], 0.1f);
}

// Slopes of class c's logit per raw feature, from the model's public fields.
double Slope(const students::LogisticRegression& m, int cls, int j) {
  const int k = static_cast<int>(m.classes().size());
  const double unit = m.standardized() ? m.feature_scale()[j] : 1.0;
  if (k == 2) return cls == 1 ? m.coef()(0, j) / unit : 0.0;
  return m.coef()(cls, j) / unit;
}

void CheckLinearFeature(const students::LogisticRegression& model, const envs::EnvSpec& spec,
                        const std::vector<float>& obs, int j, const Counterfactual* found) {
  const int current = model.Act(obs);
  std::vector<float> probe = obs;
  const auto [lo, hi] = SampleRange(spec, j);
  if (found == nullptr) {
    // Nothing along j within the space changes the action.
    for (int g = 0; g <= 200; ++g) {
      probe[j] = static_cast<float>(lo + (hi - lo) * g / 200.0);
      EXPECT_EQ(model.Act(probe), current) << "feature " << j << " at " << probe[j];
    }
    return;
  }
  EXPECT_TRUE(InSpace(spec, j, static_cast<float>(found->value)));
  probe[j] = static_cast<float>(found->value);
  EXPECT_NE(model.Act(probe), current);
  EXPECT_EQ(model.Act(probe), found->action);
  probe[j] = std::nextafter(static_cast<float>(found->value), obs[j]);
  if (probe[j] != obs[j]) {
    EXPECT_EQ(model.Act(probe), current) << "feature " << j;
  }
  // No smaller change either way flips it.
  const double size = std::abs(found->change) * (1 - 1e-5);
  for (int g = -100; g <= 100; ++g) {
    probe[j] = static_cast<float>(obs[j] + size * g / 100.0);
    if (!InSpace(spec, j, probe[j])) continue;
    EXPECT_EQ(model.Act(probe), current) << "feature " << j << " at " << probe[j];
  }
}

struct LinearCase {
  std::string env_id;
  int classes;
  bool standardize;
};

std::string LinearCaseName(const ::testing::TestParamInfo<LinearCase>& param) {
  std::string name = param.param.env_id + "_" + std::to_string(param.param.classes) +
                     (param.param.standardize ? "_standardized" : "_raw");
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

class LinearBruteForceTest : public ::testing::TestWithParam<LinearCase> {};

TEST_P(LinearBruteForceTest, FlipsExactlyAtTheBoundary) {
  const LinearCase& p = GetParam();
  const envs::EnvSpec& spec = Spec(p.env_id);
  const data::Dataset d = RandomData(spec, 400, p.classes, 11);
  students::LogRegOptions options;
  options.standardize = p.standardize;
  options.C = 100.0;
  const students::LogisticRegression model = *students::FitLogisticRegression(d, options);
  ASSERT_EQ(static_cast<int>(model.classes().size()), p.classes);
  random::Pcg64 rng(3);
  const std::vector<double> std_dev = model.feature_std();
  int closed_form_checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::vector<float> obs = RandomObs(spec, rng);
    absl::StatusOr<Counterfactuals> c = LinearCounterfactuals(model, obs, std_dev);
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->action, model.Act(obs));
    ExpectSortedBySmallestChange(*c);
    for (int j = 0; j < spec.obs_dim(); ++j) {
      CheckLinearFeature(model, spec, obs, j, ForFeature(*c, j));
    }
    CheckNearest(model, spec, obs, *c, 1e-5);
    CheckNothingNearer(model, spec, obs, *c, rng);
    // Where the unbounded closed form stays in the space, it is the answer.
    const students::LogisticRegression::Contributions e = model.Explain(obs);
    const int k = static_cast<int>(model.classes().size());
    const int cur =
        static_cast<int>(std::find(model.classes().begin(), model.classes().end(), c->action) -
                         model.classes().begin());
    double best = 1e300;
    bool inside = true;
    for (int other = 0; other < k; ++other) {
      if (other == cur) continue;
      double denom = 0.0;
      for (int j = 0; j < spec.obs_dim(); ++j) {
        denom += std::abs(Slope(model, other, j) - Slope(model, cur, j)) * std_dev[j];
      }
      const double r = (e.logits[cur] - e.logits[other]) / denom;
      if (r >= best) continue;
      best = r;
      inside = true;
      for (int j = 0; j < spec.obs_dim(); ++j) {
        const double h = Slope(model, other, j) - Slope(model, cur, j);
        const double v = obs[j] + (h > 0 ? 1 : -1) * r * std_dev[j];
        inside =
            inside && spec.observation_space.low[j] <= v && v <= spec.observation_space.high[j];
      }
    }
    if (inside) {
      ASSERT_TRUE(c->nearest.has_value());
      EXPECT_NEAR(c->nearest->distance, best, 1e-5 * std::max(1.0, best));
      ++closed_form_checked;
    }
  }
  EXPECT_GT(closed_form_checked, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Models, LinearBruteForceTest,
    ::testing::Values(LinearCase{"CartPole-v1", 2, false}, LinearCase{"CartPole-v1", 2, true},
                      LinearCase{"MountainCar-v0", 3, false}, LinearCase{"MountainCar-v0", 2, true},
                      LinearCase{"Acrobot-v1", 3, true}, LinearCase{"Acrobot-v1", 3, false}),
    LinearCaseName);

}  // namespace
}  // namespace xrl::explain
