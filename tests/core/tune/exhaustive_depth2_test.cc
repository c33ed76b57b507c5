#include "core/tune/exhaustive_depth2.h"

#include <gtest/gtest.h>

#include "core/random/pcg64.h"
#include "core/tune/return_evaluator.h"

namespace xrl::tune {
namespace {

ExhaustiveDepth2Options Tiny() {
  ExhaustiveDepth2Options o;
  o.search_episodes = 4;
  o.grid_size = 3;
  o.keep = 5;
  o.bound_cells = 300;
  return o;
}

TEST(ExhaustiveDepth2Test, EnumeratesTheDocumentedCount) {
  auto r = ExhaustiveDepth2(Tiny());
  ASSERT_TRUE(r.ok()) << r.status();
  // Per root threshold i of T = 3: (3 + 6 (T + i)) (3 + 6 (2T - 1 - i)) - 3; two root features.
  EXPECT_EQ(r->trees, 2 * ((21 * 33 - 3) + (27 * 27 - 3) + (33 * 21 - 3)));
  EXPECT_GT(r->duplicates, 0);
  EXPECT_GT(r->pruned, 0);
  ASSERT_EQ(r->grid.size(), 2u);
  // Midpoints of three equal cells of the (float32) observation bounds.
  EXPECT_NEAR(r->grid[0][0], -1.2 + 0.3, 1e-7);
  EXPECT_NEAR(r->grid[1][2], 0.07 - 0.14 / 6, 1e-8);
  ASSERT_EQ(r->best.size(), 5u);
  for (size_t i = 1; i < r->best.size(); ++i) {
    EXPECT_LE(r->best[i].search_return, r->best[i - 1].search_return);
  }
}

TEST(ExhaustiveDepth2Test, PruningWarmStartAndDuplicateSkippingChangeNothing) {
  ExhaustiveDepth2Options options = Tiny();
  options.grid_size = 4;  // the smallest grid with a warm start
  auto warm = ExhaustiveDepth2(options);
  options.warm_start = false;
  auto pruned = ExhaustiveDepth2(options);
  options.bound_cells = 0;  // the speed limit alone
  auto speed = ExhaustiveDepth2(options);
  options.prune = false;
  auto full = ExhaustiveDepth2(options);
  ASSERT_TRUE(warm.ok() && pruned.ok() && speed.ok() && full.ok());
  EXPECT_EQ(full->pruned, 0);
  EXPECT_LT(pruned->steps, speed->steps);
  EXPECT_LT(speed->steps, full->steps);
  EXPECT_EQ(warm->trees, full->trees);
  for (const auto* r : {&*warm, &*pruned, &*speed}) {
    ASSERT_EQ(r->best.size(), full->best.size());
    for (size_t i = 0; i < full->best.size(); ++i) {
      EXPECT_EQ(r->best[i].search_return, full->best[i].search_return) << i;
      EXPECT_EQ(r->best[i].tree, full->best[i].tree) << i;
    }
  }
  // The proven bound is above every tree, and tighter with the cell grid.
  EXPECT_GE(pruned->return_bound, full->best[0].search_return);
  EXPECT_LT(pruned->return_bound, speed->return_bound);
}

TEST(ExhaustiveDepth2Test, NoGridTreeBeatsTheBestAndScoresAreExact) {
  const ExhaustiveDepth2Options options = Tiny();
  auto r = ExhaustiveDepth2(options);
  ASSERT_TRUE(r.ok());
  auto evaluator = ReturnEvaluator::Create("MountainCar-v0", 4, 70000);
  for (const ScoredTree& s : r->best) {
    ASSERT_TRUE(evaluator->Check(s.tree).ok());
    EXPECT_EQ(evaluator->MeanReturn(s.tree), s.search_return);
  }
  // Random full depth-2 trees on the grid, any features, thresholds and actions.
  random::Pcg64 rng(7);
  const auto pick = [&](int n) { return static_cast<int>(rng.NextUint64() % n); };
  for (int k = 0; k < 300; ++k) {
    CompactTree t;
    t.nodes.resize(7);
    for (int n = 0; n < 3; ++n) {
      const int f = pick(2);
      t.nodes[n] = {f, r->grid[f][pick(3)], 2 * n + 1, 2 * n + 2, 0};
    }
    for (int n = 3; n < 7; ++n) t.nodes[n] = {-1, 0.0, -1, -1, pick(3)};
    EXPECT_LE(evaluator->MeanReturn(t), r->best[0].search_return);
  }
}

TEST(ExhaustiveDepth2Test, ValidatesAndCancels) {
  ExhaustiveDepth2Options o = Tiny();
  o.grid_size = 1;
  EXPECT_NE(ExhaustiveDepth2(o).status().message().find("grid_size"), std::string::npos);
  o = Tiny();
  o.keep = 0;
  EXPECT_NE(ExhaustiveDepth2(o).status().message().find("keep"), std::string::npos);
  o = Tiny();
  o.bound_cells = 1;
  EXPECT_NE(ExhaustiveDepth2(o).status().message().find("bound_cells"), std::string::npos);
  o = Tiny();
  o.search_episodes = 0;
  EXPECT_NE(ExhaustiveDepth2(o).status().message().find("search_episodes"), std::string::npos);
  o = Tiny();
  o.low = {0.0};
  EXPECT_EQ(ExhaustiveDepth2(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = Tiny();
  o.env_id = "CartPole-v1";  // unbounded velocities: a range is required
  EXPECT_NE(ExhaustiveDepth2(o).status().message().find("unbounded"), std::string::npos);
  util::CancelToken cancel;
  cancel.Cancel();
  EXPECT_EQ(ExhaustiveDepth2(Tiny(), &cancel).status().code(), absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace xrl::tune
