#include "core/tune/tune_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/students/cart.h"
#include "core/tune/compact_tree.h"
#include "core/tune/return_evaluator.h"
#include "tests/fake_policies.h"

namespace xrl::tune {
namespace {

// A depth-2 behaviour-cloning tree of the PD controller: a real imitation start, quick to get.
students::DecisionTree SmallCartPoleTree() {
  const testing::CartPolePdPolicy teacher;
  const data::Dataset d = *data::Collect(teacher, {300, 20000});
  students::CartOptions cart;
  cart.max_depth = 2;
  return *students::FitCart(d, cart);
}

TuneOptions Small() {
  TuneOptions o;
  o.search_episodes = 8;
  o.budget = 150;
  return o;
}

// A one-split CartPole tree on the pole angle with the actions the wrong way round.
students::DecisionTree Backwards() {
  CompactTree t;
  t.nodes = {{2, 0.0, 1, 2, 0}, {-1, 0.0, -1, -1, 1}, {-1, 0.0, -1, -1, 0}};
  return t.ToDecisionTree("CartPole-v1", 4, 2);
}

TEST(ReturnEvaluatorTest, ScoresWhatEvaluateReports) {
  const students::DecisionTree tree = SmallCartPoleTree();
  auto evaluator = ReturnEvaluator::Create("CartPole-v1", 7, 70000);
  ASSERT_TRUE(evaluator.ok());
  const CompactTree compact = CompactTree::From(tree);
  ASSERT_TRUE(evaluator->Check(compact).ok());
  std::vector<float> visited;
  const double mean = evaluator->MeanReturn(compact, &visited);
  const eval::EvalResult expected = *eval::Evaluate(tree, {7, 70000});
  EXPECT_EQ(mean, expected.mean);
  int steps = 0;
  for (int l : expected.lengths) steps += l;
  EXPECT_EQ(visited.size(), static_cast<size_t>(steps) * 4);
  EXPECT_EQ(evaluator->MeanReturn(compact), mean);  // repeatable
}

// MeanReturnAbove: exact at or above the floor; below it, a value in [mean, floor), for envs whose
// step reward is bounded above by a positive (CartPole-v1) or non-positive bound.
TEST(ReturnEvaluatorTest, MeanReturnAboveIsExactAboveTheFloorAndABoundBelowIt) {
  struct Case {
    const char* env;
    CompactTree tree;
  };
  CompactTree cart_good = CompactTree::From(SmallCartPoleTree());
  CompactTree cart_bad = CompactTree::From(Backwards());
  CompactTree car, acrobot;
  car.nodes = {{1, 0.0, 1, 2, 0}, {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 2}};  // push with v
  acrobot.nodes = {{4, 0.0, 1, 2, 0}, {-1, 0.0, -1, -1, 2}, {-1, 0.0, -1, -1, 0}};
  CompactTree car_stuck = car, acrobot_stuck = acrobot;
  car_stuck.nodes[1].action = car_stuck.nodes[2].action = 1;
  acrobot_stuck.nodes[1].action = acrobot_stuck.nodes[2].action = 1;
  const std::vector<Case> cases = {{"CartPole-v1", cart_good}, {"CartPole-v1", cart_bad},
                                   {"MountainCar-v0", car},    {"MountainCar-v0", car_stuck},
                                   {"Acrobot-v1", acrobot},    {"Acrobot-v1", acrobot_stuck}};
  for (const Case& c : cases) {
    auto evaluator = ReturnEvaluator::Create(c.env, 20, 70000);
    ASSERT_TRUE(evaluator.ok());
    const double mean = evaluator->MeanReturn(c.tree);
    for (double floor : {-std::numeric_limits<double>::infinity(), mean - 50.0, mean - 1e-9, mean,
                         mean + 1e-9, mean + 5.0, mean + 100.0}) {
      const double v = evaluator->MeanReturnAbove(c.tree, floor);
      if (mean >= floor) {
        EXPECT_EQ(v, mean) << c.env << " floor " << floor;
      } else {
        EXPECT_LT(v, floor) << c.env << " floor " << floor;
        EXPECT_GE(v, mean) << c.env << " floor " << floor;
      }
    }
  }
  // The stop saves work: a stuck Acrobot-v1 tree (500 steps an episode, mean -500) is known to
  // lose against -100 once its first 4 episodes are in, far sooner than 20 full episodes.
  auto evaluator = ReturnEvaluator::Create("Acrobot-v1", 20, 70000);
  ASSERT_EQ(evaluator->MeanReturn(acrobot_stuck), -500.0);
  EXPECT_EQ(evaluator->MeanReturnAbove(acrobot_stuck, -100.0), -2001.0 / 20);
}

TEST(ReturnEvaluatorTest, RejectsBadTreesAndSettings) {
  auto evaluator = ReturnEvaluator::Create("CartPole-v1", 3, 0);
  ASSERT_TRUE(evaluator.ok());
  CompactTree t;
  t.nodes = {{4, 0.0, 1, 2, 0}, {}, {}};
  EXPECT_NE(evaluator->Check(t).message().find("node 0"), std::string::npos);
  t.nodes = {{0, 0.0, 1, 2, 0}, {-1, 0.0, -1, -1, 2}, {}};
  EXPECT_NE(evaluator->Check(t).message().find("node 1"), std::string::npos);
  EXPECT_EQ(ReturnEvaluator::Create("CartPole-v1", 0, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReturnEvaluator::Create("Pong-v5", 1, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CompactTreeTest, ReachableRenumbersInPreorder) {
  CompactTree t;
  // Root's left child is a leaf at index 1; nodes 3 and 4 are unreachable leftovers.
  t.nodes = {{0, 0.5, 1, 2, 0},  {-1, 9.0, -1, -1, 1}, {1, 0.2, 5, 6, 0}, {-1, 0, -1, -1, 2},
             {-1, 0, -1, -1, 2}, {-1, 0, -1, -1, 0},   {-1, 0, -1, -1, 2}};
  const CompactTree r = t.Reachable();
  ASSERT_EQ(r.nodes.size(), 5u);
  EXPECT_EQ(r.nodes[0], (CompactNode{0, 0.5, 1, 2, 0}));
  EXPECT_EQ(r.nodes[1], (CompactNode{-1, 0.0, -1, -1, 1}));
  EXPECT_EQ(r.nodes[2], (CompactNode{1, 0.2, 3, 4, 0}));
  EXPECT_EQ(r.nodes[3].action, 0);
  EXPECT_EQ(r.nodes[4].action, 2);
  const float obs[2] = {0.7f, 0.3f};
  EXPECT_EQ(r.Act(obs), t.Act(obs));
  // Placeholder statistics keep the actions through a save and load.
  const students::DecisionTree tree = r.ToDecisionTree("MountainCar-v0", 2, 3);
  auto loaded = students::DecisionTree::FromJson(tree.ToJson());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(CompactTree::From(*loaded), r);
}

TEST(TuneTreeTest, NeverWorseThanTheStartOnTheSearchSet) {
  const students::DecisionTree start = SmallCartPoleTree();
  for (uint64_t seed : {0, 1, 2}) {
    TuneOptions options = Small();
    options.seed = seed;
    auto r = TuneTree(start, options);
    ASSERT_TRUE(r.ok()) << r.status();
    const double start_return = eval::Evaluate(start, {8, 70000})->mean;
    EXPECT_EQ(r->start_search_return, start_return);
    EXPECT_GE(r->search_return, r->start_search_return);
    // The reported search return is the returned tree's, as Evaluate measures it.
    EXPECT_EQ(eval::Evaluate(*r->tree, {8, 70000})->mean, r->search_return);
    EXPECT_LE(r->evaluations, options.budget);
    EXPECT_GE(r->cmaes_runs, 1);
    // Same structure as the start.
    ASSERT_EQ(r->tree->nodes().size(), start.nodes().size());
    for (size_t i = 0; i < start.nodes().size(); ++i) {
      EXPECT_EQ(r->tree->nodes()[i].left, start.nodes()[i].left);
      EXPECT_EQ(r->tree->nodes()[i].right, start.nodes()[i].right);
    }
  }
}

TEST(TuneTreeTest, LeafActionsFixABackwardsTree) {
  const students::DecisionTree start = Backwards();
  TuneOptions options = Small();
  options.budget = 20;
  auto r = TuneTree(start, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(r->start_search_return, 15.0);
  EXPECT_GT(r->search_return, 35.0);  // pole-angle bang-bang control: ~40 steps
  EXPECT_EQ(r->leaf_changes, 2);
  EXPECT_EQ(r->tree->nodes()[1].action, 0);
  EXPECT_EQ(r->tree->nodes()[2].action, 1);
  options.tune_leaf_actions = false;
  auto fixed = TuneTree(start, options);
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(fixed->leaf_changes, 0);
  EXPECT_EQ(fixed->tree->nodes()[1].action, 1);
}

TEST(TuneTreeTest, SplitFeaturesMoveFindsTheAngularVelocity) {
  // One split on the cart position is hopeless; on the pole's angular velocity it balances long.
  CompactTree t;
  t.nodes = {{0, 0.0, 1, 2, 0}, {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 1}};
  TuneOptions options = Small();
  options.budget = 60;
  options.tune_split_features = true;
  auto r = TuneTree(t.ToDecisionTree("CartPole-v1", 4, 2), options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GE(r->feature_changes, 1);
  EXPECT_NE(r->tree->nodes()[0].feature, 0);
  EXPECT_GT(r->search_return, 2 * r->start_search_return);
}

TEST(TuneTreeTest, StopsAtTheCeiling) {
  TuneOptions options = Small();
  options.budget = 400;
  options.search_episodes = 2;
  // Push the way the pole turns unless it leans far the other way.
  CompactTree t;
  t.nodes = {{3, 0.0, 1, 4, 0},   {2, 0.05, 2, 3, 0},   {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 1},
             {2, -0.05, 5, 6, 0}, {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 1}};
  auto first = TuneTree(t.ToDecisionTree("CartPole-v1", 4, 2), options);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->search_return, 500.0);  // every search episode to the time limit
  EXPECT_LT(first->evaluations, options.budget);
  auto again = TuneTree(*first->tree, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->evaluations, 1);
  EXPECT_EQ(again->cmaes_runs, 0);
  EXPECT_TRUE(CompactTree::From(*again->tree) == CompactTree::From(*first->tree));
}

TEST(TuneTreeTest, SameSeedSameTree) {
  const students::DecisionTree start = SmallCartPoleTree();
  auto a = TuneTree(start, Small());
  auto b = TuneTree(start, Small());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->tree->Equal(*b->tree));
  EXPECT_EQ(a->search_return, b->search_return);
  EXPECT_EQ(a->evaluations, b->evaluations);
}

TEST(TuneTreeTest, StatisticsDescribeTheTunedTreeAndSurviveASaveAndLoad) {
  auto r = TuneTree(SmallCartPoleTree(), Small());
  ASSERT_TRUE(r.ok());
  const students::DecisionTree& tree = *r->tree;
  const eval::EvalResult eval = *eval::Evaluate(tree, {8, 70000});
  int steps = 0;
  for (int l : eval.lengths) steps += l;
  EXPECT_EQ(tree.nodes()[0].samples, steps);
  for (const students::TreeNode& n : tree.nodes()) {
    if (n.is_leaf()) continue;
    EXPECT_EQ(n.samples, tree.nodes()[n.left].samples + tree.nodes()[n.right].samples);
  }
  auto loaded = students::DecisionTree::FromJson(tree.ToJson());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE(loaded->Equal(tree));
}

TEST(TuneTreeTest, RoundingKeepsReadableThresholdsOnlyIfNoWorse) {
  const students::DecisionTree start = SmallCartPoleTree();
  TuneOptions options = Small();
  options.round_digits = 2;
  auto r = TuneTree(start, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LE(r->evaluations, options.budget);
  EXPECT_GE(r->search_return, r->start_search_return);
  auto unrounded_options = Small();
  unrounded_options.budget = options.budget - 1;  // the same search, without the check
  auto unrounded = TuneTree(start, unrounded_options);
  ASSERT_TRUE(unrounded.ok());
  if (r->rounded) {
    EXPECT_GE(r->search_return, unrounded->search_return);
    for (const students::TreeNode& n : r->tree->nodes()) {
      if (n.is_leaf()) continue;
      char two[32];
      std::snprintf(two, sizeof two, "%.2g", n.threshold);
      EXPECT_EQ(std::strtod(two, nullptr), n.threshold);
    }
  } else {
    EXPECT_TRUE(r->tree->Equal(*unrounded->tree));
  }
}

TEST(TuneTreeTest, BudgetIsRespectedEvenWhenTiny) {
  const students::DecisionTree start = SmallCartPoleTree();
  for (int64_t budget : {1, 2, 3, 10}) {
    TuneOptions options = Small();
    options.budget = budget;
    options.round_digits = 3;
    int64_t last = 0;
    auto r = TuneTree(start, options, nullptr,
                      [&](const TuneProgress& p) { last = std::max(last, p.evaluations); });
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LE(r->evaluations, budget);
    EXPECT_LE(last, budget);
    EXPECT_GE(r->search_return, r->start_search_return);
  }
}

TEST(TuneTreeTest, ProgressNeverGoesDownAndCancelIsHonoured) {
  const students::DecisionTree start = SmallCartPoleTree();
  std::vector<TuneProgress> seen;
  auto r = TuneTree(start, Small(), nullptr, [&](const TuneProgress& p) { seen.push_back(p); });
  ASSERT_TRUE(r.ok());
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().evaluations, 1);
  for (size_t i = 1; i < seen.size(); ++i) {
    EXPECT_GE(seen[i].evaluations, seen[i - 1].evaluations);
    EXPECT_GE(seen[i].best_search_return, seen[i - 1].best_search_return);
  }
  EXPECT_EQ(seen.back().best_search_return, r->search_return);

  util::CancelToken cancel;
  int64_t when = 0;
  auto cancelled = TuneTree(start, Small(), &cancel, [&](const TuneProgress& p) {
    if (p.evaluations >= 30 && when == 0) {
      when = p.evaluations;
      cancel.Cancel();
    }
  });
  EXPECT_EQ(cancelled.status().code(), absl::StatusCode::kCancelled);
  util::CancelToken before;
  before.Cancel();
  EXPECT_EQ(TuneTree(start, Small(), &before).status().code(), absl::StatusCode::kCancelled);
}

TEST(TuneOptionsTest, ValidateAndJsonNameTheField) {
  const auto message = [](const TuneOptions& o) { return std::string(o.Validate().message()); };
  EXPECT_TRUE(TuneOptions{}.Validate().ok());
  TuneOptions o;
  o.search_episodes = 0;
  EXPECT_NE(message(o).find("search_episodes"), std::string::npos);
  o = {};
  o.budget = 0;
  EXPECT_NE(message(o).find("budget"), std::string::npos);
  o = {};
  o.initial_sigma = -1.0;
  EXPECT_NE(message(o).find("initial_sigma"), std::string::npos);
  o = {};
  o.round_digits = 18;
  EXPECT_NE(message(o).find("round_digits"), std::string::npos);
  EXPECT_EQ(TuneTree(SmallCartPoleTree(), o).status().code(), absl::StatusCode::kInvalidArgument);

  TuneOptions custom;
  custom.budget = 77;
  custom.search_seed = 123;
  custom.tune_split_features = true;
  custom.round_digits = 3;
  TuneOptions read;
  ASSERT_TRUE(ApplyJson(ToJson(custom), &read).ok());
  EXPECT_EQ(read, custom);
  TuneOptions untouched;
  const absl::Status bad = ApplyJson({{"budget", 5}, {"bugdet", 5}}, &untouched);
  EXPECT_NE(bad.message().find("bugdet"), std::string::npos);
  EXPECT_EQ(untouched, TuneOptions{});
  EXPECT_NE(ApplyJson({{"seed", "x"}}, &untouched).message().find("seed"), std::string::npos);
}

}  // namespace
}  // namespace xrl::tune
