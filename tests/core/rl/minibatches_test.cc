// ForEachMinibatch: what each mini-batch holds, the order of the epochs, advantage normalisation,
// the averaged losses and cancellation.
#include "core/rl/minibatches.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace xrl::rl {
namespace {

// 3 steps x 5 environments; observation column i is (i, -i), log-prob i / 10, advantage i^2 / 7,
// return 100 + i.
struct Fixture {
  RolloutBuffer rollout{2, 3, 5};
  GaeOutputs gae;
  PpoConfig config;
  Fixture() {
    for (int i = 0; i < rollout.size(); ++i) {
      rollout.obs(0, i) = static_cast<float>(i);
      rollout.obs(1, i) = static_cast<float>(-i);
      rollout.log_probs[i] = static_cast<float>(i / 10.0);
      gae.advantages.push_back(i * i / 7.0);
      gae.returns.push_back(100.0 + i);
    }
    config.n_epochs = 2;
    config.batch_size = 4;
    config.normalize_advantage = false;
  }
};

TEST(MinibatchesTest, EveryEpochVisitsEverySampleOnceInTheConfiguredBatches) {
  Fixture f;
  random::Pcg64 rng(11);
  std::vector<std::vector<int>> epochs(1);
  std::vector<int> sizes;
  TrainProgress p;
  const bool done = ForEachMinibatch(
      f.rollout, f.gae, f.config, rng, nullptr,
      [&](const Minibatch& mb) {
        if (static_cast<int>(epochs.back().size()) == f.rollout.size()) epochs.emplace_back();
        sizes.push_back(mb.size());
        for (int k = 0; k < mb.size(); ++k) {
          const int i = mb.indices[k];
          epochs.back().push_back(i);
          EXPECT_EQ(mb.obs(0, k), static_cast<float>(i));
          EXPECT_EQ(mb.obs(1, k), static_cast<float>(-i));
          EXPECT_EQ(mb.old_log_probs[k], f.rollout.log_probs[i]);
          EXPECT_EQ(mb.advantages[k], static_cast<float>(i * i / 7.0));  // not normalised
          EXPECT_EQ(mb.returns[k], static_cast<float>(100.0 + i));
        }
        return MinibatchLosses{};
      },
      &p);
  EXPECT_TRUE(done);
  EXPECT_EQ(sizes, (std::vector<int>{4, 4, 4, 3, 4, 4, 4, 3}));
  ASSERT_EQ(epochs.size(), 2u);
  // Each epoch a permutation; the second continues shuffling the first's order (Fisher-Yates
  // with the same generator), as the trainers always did.
  random::Pcg64 replay(11);
  std::vector<int> order(f.rollout.size());
  std::iota(order.begin(), order.end(), 0);
  for (const std::vector<int>& epoch : epochs) {
    for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) {
      std::swap(order[i], order[replay.NextUint64() % static_cast<uint64_t>(i + 1)]);
    }
    EXPECT_EQ(epoch, order);
  }
}

TEST(MinibatchesTest, NormalisesEachBatchsAdvantagesToMeanZeroAndUnbiasedStdOne) {
  Fixture f;
  f.config.normalize_advantage = true;
  f.config.n_epochs = 1;
  random::Pcg64 rng(3);
  TrainProgress p;
  int batches = 0;
  ForEachMinibatch(
      f.rollout, f.gae, f.config, rng, nullptr,
      [&](const Minibatch& mb) {
        ++batches;
        const int b = mb.size();
        double mean = 0.0, var = 0.0;
        for (float a : mb.advantages) mean += a;
        mean /= b;
        for (float a : mb.advantages) var += (a - mean) * (a - mean);
        EXPECT_NEAR(mean, 0.0, 1e-6);
        EXPECT_NEAR(std::sqrt(var / (b - 1)), 1.0, 1e-6);
        return MinibatchLosses{};
      },
      &p);
  EXPECT_EQ(batches, 4);
}

TEST(MinibatchesTest, ReportsTheMeanOfTheBatchesLosses) {
  Fixture f;  // 8 batches
  random::Pcg64 rng(5);
  TrainProgress p;
  int k = 0;
  ForEachMinibatch(
      f.rollout, f.gae, f.config, rng, nullptr,
      [&](const Minibatch&) {
        ++k;  // 1..8: mean 4.5
        return MinibatchLosses{double(k), 2.0 * k, -1.0 * k, 0.5, k == 8 ? 1.0 : 0.0};
      },
      &p);
  EXPECT_DOUBLE_EQ(p.policy_loss, 4.5);
  EXPECT_DOUBLE_EQ(p.value_loss, 9.0);
  EXPECT_DOUBLE_EQ(p.entropy, -4.5);
  EXPECT_DOUBLE_EQ(p.approx_kl, 0.5);
  EXPECT_DOUBLE_EQ(p.clip_fraction, 0.125);
}

TEST(MinibatchesTest, StopsBeforeTheNextBatchOnceCancelled) {
  Fixture f;
  random::Pcg64 rng(5);
  util::CancelToken cancel;
  TrainProgress p;
  int calls = 0;
  const bool done = ForEachMinibatch(
      f.rollout, f.gae, f.config, rng, &cancel,
      [&](const Minibatch&) {
        if (++calls == 2) cancel.Cancel();
        return MinibatchLosses{};
      },
      &p);
  EXPECT_FALSE(done);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace xrl::rl
