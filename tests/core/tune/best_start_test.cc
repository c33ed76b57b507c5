#include "core/tune/best_start.h"

#include <gtest/gtest.h>

#include "core/tune/compact_tree.h"
#include "core/tune/return_evaluator.h"

namespace xrl::tune {
namespace {

// A depth-2 MountainCar-v0 tree that always pushes left: it never reaches the goal.
students::DecisionTree AlwaysLeft() {
  CompactTree t;
  t.nodes = {{1, 0.0, 1, 4, 0},  {0, -0.5, 2, 3, 0},   {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 0},
             {0, -0.3, 5, 6, 0}, {-1, 0.0, -1, -1, 0}, {-1, 0.0, -1, -1, 0}};
  return t.ToDecisionTree("MountainCar-v0", 2, 3);
}

// Small settings: the start is evaluated and kept (budget 1), the grid is coarse.
TuneOptions Small() {
  TuneOptions o;
  o.search_episodes = 6;
  o.budget = 1;
  o.exhaustive_grid = 4;
  return o;
}

double SearchReturn(const students::DecisionTree& tree, const TuneOptions& o) {
  auto evaluator = ReturnEvaluator::Create(tree.env_id(), o.search_episodes, o.search_seed);
  return evaluator->MeanReturn(CompactTree::From(tree));
}

TEST(BestStartTest, OnlyDepthTwoMountainCarTunesGetTheExhaustiveStart) {
  const TuneOptions o = Small();
  EXPECT_EQ(MaxStarts("MountainCar-v0", 2, o), 2);
  EXPECT_EQ(MaxStarts("MountainCar-v0", 3, o), 1);
  EXPECT_EQ(MaxStarts("CartPole-v1", 2, o), 1);
  TuneOptions off = o;
  off.exhaustive_grid = 0;
  EXPECT_EQ(MaxStarts("MountainCar-v0", 2, off), 1);
  EXPECT_EQ(StartKindName(StartKind::kImitation), "imitation");
  EXPECT_EQ(StartKindName(StartKind::kExhaustiveGrid), "exhaustive_grid");
}

TEST(BestStartTest, TheBetterTunedStartWinsAndEveryStartIsRecorded) {
  TuneOptions o = Small();
  o.exhaustive_grid = 8;
  std::vector<int> seen_starts;
  absl::StatusOr<BestStartResult> r =
      TuneFromBestStart(AlwaysLeft(), 2, o, nullptr, [&](int start, const TuneProgress&) {
        if (seen_starts.empty() || seen_starts.back() != start) seen_starts.push_back(start);
      });
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->starts.size(), 2u);
  EXPECT_EQ(seen_starts, (std::vector<int>{0, 1}));
  EXPECT_EQ(r->starts[0].kind, StartKind::kImitation);
  EXPECT_EQ(r->starts[1].kind, StartKind::kExhaustiveGrid);
  EXPECT_EQ(r->starts[0].start_search_return, -200.0);  // never reaches the goal
  // Pushing left forever is the worst a policy can do here; the grid's best does better.
  EXPECT_GT(r->starts[1].start_search_return, -200.0);
  EXPECT_EQ(r->start, StartKind::kExhaustiveGrid);
  for (const StartOutcome& s : r->starts) {
    EXPECT_GE(s.search_return, s.start_search_return);
    EXPECT_LE(s.evaluations, o.budget);
    EXPECT_LE(s.search_return, r->tuned.search_return);
  }
  ASSERT_TRUE(r->start_tree.has_value());
  ASSERT_TRUE(r->tuned.tree.has_value());
  EXPECT_LE(r->tuned.tree->depth(), 2);
  EXPECT_EQ(SearchReturn(*r->start_tree, o), r->tuned.start_search_return);
  EXPECT_EQ(SearchReturn(*r->tuned.tree, o), r->tuned.search_return);
  EXPECT_GE(r->wall_seconds, r->starts[1].seconds);
}

TEST(BestStartTest, SameOptionsSameTree) {
  TuneOptions o = Small();
  o.budget = 40;
  absl::StatusOr<BestStartResult> a = TuneFromBestStart(AlwaysLeft(), 2, o);
  absl::StatusOr<BestStartResult> b = TuneFromBestStart(AlwaysLeft(), 2, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->start, b->start);
  EXPECT_EQ(a->tuned.search_return, b->tuned.search_return);
  EXPECT_EQ(a->tuned.tree->ToJson(), b->tuned.tree->ToJson());
  EXPECT_GE(a->tuned.search_return, a->starts[0].search_return);
}

TEST(BestStartTest, OtherTunesAreTuneTreeAlone) {
  // Depth 3 asked for: one start, the same tree TuneTree gives.
  TuneOptions o = Small();
  o.budget = 30;
  absl::StatusOr<BestStartResult> r = TuneFromBestStart(AlwaysLeft(), 3, o);
  absl::StatusOr<TuneResult> alone = TuneTree(AlwaysLeft(), o);
  ASSERT_TRUE(r.ok() && alone.ok());
  ASSERT_EQ(r->starts.size(), 1u);
  EXPECT_EQ(r->start, StartKind::kImitation);
  EXPECT_EQ(r->tuned.tree->ToJson(), alone->tree->ToJson());
  EXPECT_EQ(r->start_tree->ToJson(), AlwaysLeft().ToJson());
}

TEST(BestStartTest, BadOptionsNameTheField) {
  TuneOptions o = Small();
  o.exhaustive_grid = 3;
  absl::StatusOr<BestStartResult> r = TuneFromBestStart(AlwaysLeft(), 2, o);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("exhaustive_grid"), std::string::npos);
  o.exhaustive_grid = 65;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o.exhaustive_grid = 0;
  EXPECT_TRUE(o.Validate().ok());
}

TEST(BestStartTest, CancelledBeforeTheSearch) {
  util::CancelToken cancel;
  cancel.Cancel();
  EXPECT_EQ(TuneFromBestStart(AlwaysLeft(), 2, Small(), &cancel).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace xrl::tune
