#include "core/explain/regions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "core/envs/registry.h"
#include "core/random/pcg64.h"
#include "core/students/cart.h"
#include "tests/env_param_name.h"

namespace xrl::explain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

float AtOrBelow(double t) {
  const float f = static_cast<float>(t);
  return static_cast<double>(f) <= t ? f : std::nextafter(f, -kInfF);
}
float Above(double t) {
  const float f = static_cast<float>(t);
  return static_cast<double>(f) > t ? f : std::nextafter(f, kInfF);
}

const envs::EnvSpec& Spec(const std::string& id) { return **envs::FindEnv(id); }

std::pair<double, double> SampleRange(const envs::EnvSpec& spec, int j) {
  const float low = spec.observation_space.low[j];
  const float high = spec.observation_space.high[j];
  return {std::isfinite(low) ? low : -3.0, std::isfinite(high) ? high : 3.0};
}

data::Dataset RandomData(const envs::EnvSpec& spec, int n, uint64_t seed) {
  random::Pcg64 rng(seed);
  data::Dataset d;
  d.env_id = spec.id;
  d.obs_dim = spec.obs_dim();
  d.num_actions = spec.num_actions();
  for (int i = 0; i < n; ++i) {
    double score = 0.0;
    for (int j = 0; j < d.obs_dim; ++j) {
      const auto [lo, hi] = SampleRange(spec, j);
      const double x = rng.Uniform(lo, hi);
      d.obs.push_back(static_cast<float>(x));
      score += (j % 2 ? 1.0 : -1.0) * (x - lo) / (hi - lo);
    }
    const int rule = static_cast<int>(std::fabs(score) * 3.7) % d.num_actions;
    const int noise = static_cast<int>(rng.NextUint64() % static_cast<uint64_t>(d.num_actions));
    d.actions.push_back(rng.NextDouble() < 0.2 ? noise : rule);
  }
  return d;
}

// ---- Boxes ----

TEST(BoxTest, IsOpenBelowAndClosedAbove) {
  const Box box = {{0.0, -kInf}, {1.0, kInf}};
  EXPECT_FALSE(box.Contains(std::vector<float>{0.0f, 5.0f}));
  EXPECT_TRUE(box.Contains(std::vector<float>{Above(0.0), 5.0f}));
  EXPECT_TRUE(box.Contains(std::vector<float>{1.0f, -5.0f}));
  EXPECT_FALSE(box.Contains(std::vector<float>{Above(1.0), 0.0f}));
  EXPECT_FALSE(box.Contains(std::vector<float>{0.5f}));
  EXPECT_EQ(Box::Unbounded(2), (Box{{-kInf, -kInf}, {kInf, kInf}}));
}

TEST(BoxTest, FloatRangeHoldsTheFloat32ValuesInsideTheSpace) {
  auto r = FloatRange(0.1, 0.2, -kInfF, kInfF);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->first, Above(0.1));
  EXPECT_EQ(r->second, AtOrBelow(0.2));
  r = FloatRange(-kInf, kInf, -1.0f, 2.0f);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(*r, std::make_pair(-1.0f, 2.0f));
  r = FloatRange(-kInf, kInf, -kInfF, kInfF);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->first, -std::numeric_limits<float>::max());
  // No float32 strictly between 1.0f and its successor.
  const double one = 1.0;
  EXPECT_FALSE(FloatRange(one, one + 1e-9, -kInfF, kInfF).has_value());
  EXPECT_FALSE(FloatRange(3.0, 4.0, -1.0f, 2.0f).has_value());
}

TEST(LeafBoxesTest, ContainExactlyTheObservationsReachingEachLeaf) {
  const envs::EnvSpec& spec = Spec("CartPole-v1");
  students::CartOptions options;
  options.max_depth = 4;
  const students::DecisionTree tree = *students::FitCart(RandomData(spec, 500, 1), options);
  const std::vector<LeafBox> leaves = LeafBoxes(tree);
  EXPECT_EQ(static_cast<int>(leaves.size()), tree.num_leaves());
  random::Pcg64 rng(2);
  for (int k = 0; k < 2000; ++k) {
    std::vector<float> x(4);
    for (int j = 0; j < 4; ++j) x[j] = static_cast<float>(rng.Uniform(-3, 3));
    // Put one feature exactly on a side of a split.
    const students::TreeNode& n = tree.nodes()[rng.NextUint64() % tree.nodes().size()];
    if (!n.is_leaf()) x[n.feature] = k % 2 ? AtOrBelow(n.threshold) : Above(n.threshold);
    int inside = 0;
    for (const LeafBox& leaf : leaves) {
      const bool contains = leaf.box.Contains(x);
      inside += contains;
      EXPECT_EQ(contains, tree.Leaf(x) == leaf.node);
    }
    EXPECT_EQ(inside, 1);
  }
}

// ---- Parsing ----

TEST(ParseRegionQueryTest, ReadsTermsAsExactFloat32Bounds) {
  absl::StatusOr<Box> box =
      ParseRegionQuery("CartPole-v1", "Pole Angle>0.1,Pole Angular Velocity>0");
  ASSERT_TRUE(box.ok()) << box.status();
  EXPECT_EQ(*box, (Box{{-kInf, -kInf, 0.1, 0.0}, {kInf, kInf, kInf, kInf}}));

  box = ParseRegionQuery("CartPole-v1",
                         "  Cart Position <= 1 , Cart Position>=-1, Cart Velocity < 0.5 ,"
                         "Pole Angle = 0.1, Cart Velocity<2");
  ASSERT_TRUE(box.ok()) << box.status();
  EXPECT_EQ(box->upper[0], 1.0);
  // For float32 x: x >= -1 exactly when x > the float32 below -1, x < 0.5 when x <= the float32
  // below 0.5, x = 0.1 when x is float32(0.1).
  EXPECT_EQ(box->lower[0], std::nextafter(-1.0f, -kInfF));
  EXPECT_EQ(box->upper[1], std::nextafter(0.5f, -kInfF));
  EXPECT_EQ(box->lower[1], -kInf);
  EXPECT_EQ(box->upper[2], 0.1f);
  EXPECT_EQ(box->lower[2], std::nextafter(0.1f, -kInfF));
  EXPECT_TRUE(box->Contains(std::vector<float>{-1.0f, 0.4999f, 0.1f, 0.0f}));
  EXPECT_FALSE(box->Contains(std::vector<float>{-1.0f, 0.5f, 0.1f, 0.0f}));
  EXPECT_FALSE(box->Contains(std::vector<float>{std::nextafter(-1.0f, -kInfF), 0.f, 0.1f, 0.f}));
  EXPECT_FALSE(box->Contains(std::vector<float>{0.f, 0.f, std::nextafter(0.1f, kInfF), 0.f}));

  box = ParseRegionQuery("MountainCar-v0", "   ");
  ASSERT_TRUE(box.ok()) << box.status();
  EXPECT_EQ(*box, Box::Unbounded(2));
}

TEST(ParseRegionQueryTest, BadQueriesAreInvalidArgumentsNamingTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"Pole Angel>0.1", "unknown feature 'Pole Angel'"},
      {"Pole Angel>0.1",
       "CartPole-v1 features: Cart Position, Cart Velocity, Pole Angle, "
       "Pole Angular Velocity"},
      {"Pole Angle", "term 1 ('Pole Angle') is malformed: no operator"},
      {"Pole Angle>0.1,,Cart Position<1", "term 2 ('') is malformed"},
      {">0.1", "no feature name"},
      {"Pole Angle>", "no number"},
      {"Pole Angle>>0.1", "unknown operator"},
      {"Pole Angle=<0.1", "unknown operator"},
      {"Pole Angle>abc", "'abc' is not a number"},
      {"Pole Angle>0.1x", "'0.1x' is not a number"},
      {"Pole Angle>nan", "the number is NaN"},
      {"Pole Angle=inf", "no finite float32 equals inf"},
      {"Pole Angle>0.2,Pole Angle<0.1", "empty region: no value of Pole Angle"},
      {"Pole Angle>0.1,Pole Angle<=0.1", "empty region: no value of Pole Angle"},
      {"Cart Position>5",
       "no float32 value of Cart Position in (5, inf] lies in the observation "
       "space [-4.8"},
      {"Pole Angle>0.1,Pole Angle<=0.1000000001", "no float32 value of Pole Angle"},
      {std::string(5000, ' '), "at most 4096"},
  };
  for (const auto& [query, message] : cases) {
    absl::StatusOr<Box> box = ParseRegionQuery("CartPole-v1", query);
    ASSERT_FALSE(box.ok()) << query;
    EXPECT_EQ(box.status().code(), absl::StatusCode::kInvalidArgument) << query;
    EXPECT_NE(box.status().message().find(message), std::string::npos)
        << query << ": " << box.status();
  }
  EXPECT_EQ(ParseRegionQuery("Pong-v5", "x>0").status().code(), absl::StatusCode::kInvalidArgument);
}

// ---- Queries against an exhaustive grid ----

// Per feature: the smallest float32 above every threshold and the query's lower bound, the
// space's lower bound (or the lowest float32) and three evenly spaced values, kept inside the
// query and the space. Their product meets every leaf box that shares a point with the query: in
// each feature, the smallest float32 of leaf box ∩ query ∩ space is one of them.
std::vector<std::vector<float>> GridAxes(const students::DecisionTree& tree,
                                         const envs::EnvSpec& spec, const Box& query) {
  std::vector<std::vector<float>> axes(spec.obs_dim());
  for (int j = 0; j < spec.obs_dim(); ++j) {
    const float low = spec.observation_space.low[j];
    const float high = spec.observation_space.high[j];
    std::set<float> values = {std::isfinite(low) ? low : -std::numeric_limits<float>::max()};
    if (std::isfinite(query.lower[j])) values.insert(Above(query.lower[j]));
    for (const students::TreeNode& n : tree.nodes()) {
      if (!n.is_leaf() && n.feature == j) values.insert(Above(n.threshold));
    }
    const auto [lo, hi] = SampleRange(spec, j);
    for (int g = 0; g <= 2; ++g) values.insert(static_cast<float>(lo + (hi - lo) * g / 2.0));
    for (float v : values) {
      if (query.lower[j] < v && v <= query.upper[j] && low <= v && v <= high) {
        axes[j].push_back(v);
      }
    }
  }
  return axes;
}

template <typename Visit>
void ForEachPoint(const std::vector<std::vector<float>>& axes, Visit visit) {
  std::vector<size_t> index(axes.size(), 0);
  for (const auto& a : axes) {
    if (a.empty()) return;
  }
  std::vector<float> x(axes.size());
  while (true) {
    for (size_t j = 0; j < axes.size(); ++j) x[j] = axes[j][index[j]];
    visit(x);
    size_t j = 0;
    while (j < axes.size() && ++index[j] == axes[j].size()) index[j++] = 0;
    if (j == axes.size()) return;
  }
}

Box RandomQuery(const envs::EnvSpec& spec, random::Pcg64& rng) {
  Box box = Box::Unbounded(spec.obs_dim());
  for (int j = 0; j < spec.obs_dim(); ++j) {
    const auto [lo, hi] = SampleRange(spec, j);
    const double a = rng.Uniform(lo, hi);
    const double b = rng.Uniform(lo, hi);
    const double u = rng.NextDouble();
    if (u < 0.3) continue;  // unbounded
    if (u < 0.5) {
      box.lower[j] = std::min(a, b);
    } else if (u < 0.7) {
      box.upper[j] = std::max(a, b);
    } else {
      box.lower[j] = std::min(a, b);
      box.upper[j] = std::max(a, b);
    }
  }
  return box;
}

class RegionQueryTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RegionQueryTest, MatchesAnExhaustiveGridOfTheQueryBox) {
  const envs::EnvSpec& spec = Spec(GetParam());
  const data::Dataset data = RandomData(spec, 600, 5);
  random::Pcg64 rng(9);
  for (int depth = 1; depth <= 4; ++depth) {
    students::CartOptions options;
    options.max_depth = depth;
    const students::DecisionTree tree = *students::FitCart(data, options);
    for (int trial = 0; trial < 8; ++trial) {
      const Box query = RandomQuery(spec, rng);
      absl::StatusOr<std::vector<Region>> regions = QueryRegions(tree, query, &data);
      ASSERT_TRUE(regions.ok()) << regions.status();

      std::set<int> hit;
      std::set<int> actions;
      ForEachPoint(GridAxes(tree, spec, query), [&](const std::vector<float>& x) {
        hit.insert(tree.Leaf(x));
        actions.insert(tree.Act(x));
      });
      std::set<int> returned;
      for (const Region& r : *regions) {
        returned.insert(r.leaf);
        EXPECT_EQ(r.action, tree.nodes()[r.leaf].action);
        EXPECT_EQ(r.action_name, spec.action_names[r.action]);
        ASSERT_TRUE(r.states.has_value());
        int in_leaf = 0;
        int in_both = 0;
        for (int i = 0; i < data.size(); ++i) {
          if (tree.Leaf(data.row(i)) != r.leaf) continue;
          EXPECT_TRUE(r.box.Contains(data.row(i)));
          ++in_leaf;
          in_both += query.Contains(data.row(i));
        }
        EXPECT_EQ(r.states->in_leaf, in_leaf);
        EXPECT_EQ(r.states->in_leaf_and_query, in_both);
        EXPECT_DOUBLE_EQ(r.states->share_in_leaf, in_leaf / 600.0);
        EXPECT_DOUBLE_EQ(r.states->share_in_leaf_and_query, in_both / 600.0);
      }
      EXPECT_EQ(returned, hit);
      for (int a = 0; a < spec.num_actions(); ++a) {
        absl::StatusOr<bool> chooses = ChoosesAction(tree, query, a);
        ASSERT_TRUE(chooses.ok()) << chooses.status();
        EXPECT_EQ(*chooses, actions.count(a) > 0) << "action " << a;
        absl::StatusOr<std::optional<std::vector<float>>> w = FindActionWitness(tree, query, a);
        ASSERT_TRUE(w.ok());
        ASSERT_EQ(w->has_value(), *chooses);
        if (*chooses) {
          EXPECT_TRUE(query.Contains(**w));
          EXPECT_TRUE(spec.observation_space.Contains(**w));
          EXPECT_EQ(tree.Act(**w), a);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Envs, RegionQueryTest,
                         ::testing::Values("CartPole-v1", "MountainCar-v0", "Acrobot-v1"),
                         testing::EnvParamName);

TEST(RegionQueryTest, WholeSpaceSharesSumToOne) {
  const envs::EnvSpec& spec = Spec("MountainCar-v0");
  const data::Dataset data = RandomData(spec, 300, 4);
  students::CartOptions options;
  options.max_depth = 3;
  const students::DecisionTree tree = *students::FitCart(data, options);
  absl::StatusOr<std::vector<Region>> regions =
      QueryRegions(tree, *ParseRegionQuery(spec.id, ""), &data);
  ASSERT_TRUE(regions.ok()) << regions.status();
  double total = 0.0;
  for (const Region& r : *regions) {
    total += r.states->share_in_leaf;
    EXPECT_EQ(r.states->in_leaf, r.states->in_leaf_and_query);
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  absl::StatusOr<std::vector<Region>> without = QueryRegions(tree, Box::Unbounded(2));
  ASSERT_TRUE(without.ok());
  ASSERT_EQ(without->size(), regions->size());
  for (const Region& r : *without) EXPECT_FALSE(r.states.has_value());
}

TEST(RegionQueryTest, ExactAnswerAtAThresholdAndOutsideTheSpace) {
  // MountainCar: Velocity <= 0 -> left; Position <= -1.5 (outside the space) -> 1; else 2.
  students::TreeNode split0;
  split0.feature = 1;
  split0.left = 1;
  split0.right = 2;
  students::TreeNode split1;
  split1.feature = 0;
  split1.threshold = -1.5;
  split1.left = 3;
  split1.right = 4;
  auto leaf = [](int action) {
    students::TreeNode n;
    n.action = action;
    n.value = {0, 0, 0};
    n.value[action] = 1;
    return n;
  };
  const students::DecisionTree tree("MountainCar-v0", 2, 3,
                                    {split0, leaf(0), split1, leaf(1), leaf(2)});
  // "Velocity >= 0" holds velocity 0, which goes left (0 <= 0); "Velocity > 0" does not.
  EXPECT_TRUE(*ChoosesAction(tree, *ParseRegionQuery("MountainCar-v0", "Velocity>=0"), 0));
  EXPECT_FALSE(*ChoosesAction(tree, *ParseRegionQuery("MountainCar-v0", "Velocity>0"), 0));
  // Action 1 needs Position <= -1.5, which no observation of the space has.
  EXPECT_FALSE(*ChoosesAction(tree, Box::Unbounded(2), 1));
  EXPECT_TRUE(*ChoosesAction(tree, Box::Unbounded(2), 2));
  absl::StatusOr<std::vector<Region>> regions =
      QueryRegions(tree, *ParseRegionQuery("MountainCar-v0", "Velocity>0"));
  ASSERT_TRUE(regions.ok());
  ASSERT_EQ(regions->size(), 1u);
  EXPECT_EQ((*regions)[0].leaf, 4);
  EXPECT_EQ((*regions)[0].box, (Box{{-1.5, 0.0}, {kInf, kInf}}));
  EXPECT_EQ((*regions)[0].action_name, "Accelerate to the right");
}

TEST(RegionQueryTest, BadInputsAreInvalidArguments) {
  const envs::EnvSpec& spec = Spec("MountainCar-v0");
  const data::Dataset data = RandomData(spec, 50, 4);
  const students::DecisionTree tree = *students::FitCart(data, {});
  EXPECT_EQ(QueryRegions(tree, Box::Unbounded(3)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(QueryRegions(tree, Box{{0.0, std::nan("")}, {1.0, 1.0}}).status().code(),
            absl::StatusCode::kInvalidArgument);
  const data::Dataset other = RandomData(Spec("CartPole-v1"), 10, 4);
  absl::StatusOr<std::vector<Region>> mismatch = QueryRegions(tree, Box::Unbounded(2), &other);
  EXPECT_EQ(mismatch.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(mismatch.status().message().find("dataset is of CartPole-v1"), std::string::npos);
  absl::StatusOr<bool> bad_action = ChoosesAction(tree, Box::Unbounded(2), 3);
  EXPECT_EQ(bad_action.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad_action.status().message().find("action 3 is out of range"), std::string::npos);
}

}  // namespace
}  // namespace xrl::explain
