#include "core/tune/mountain_car_bound.h"

#include <gtest/gtest.h>

#include <memory>

#include "core/envs/registry.h"
#include "core/random/pcg64.h"

namespace xrl::tune {
namespace {

// Runs `act` from every reset seed and checks, at every state of every episode that terminates,
// that the bound never exceeds the steps it really took from there. Returns the mean ratio
// bound / steps at the start states.
template <typename Act>
double CheckAlongEpisodes(const MountainCarStepBound& bound, Act act, int episodes) {
  std::unique_ptr<envs::Env> env = *envs::MakeEnv("MountainCar-v0");
  env->set_max_episode_steps(0);  // no time limit: follow every episode to the goal
  std::vector<float> obs(2);
  double ratio = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env->Reset(1000 + e, obs);
    std::vector<std::pair<float, float>> states;
    bool done = false;
    for (int t = 0; t < 5000 && !done; ++t) {
      states.push_back({obs[0], obs[1]});
      done = env->Step(act(obs, t), obs).terminated;
    }
    EXPECT_TRUE(done) << e;
    const int steps = static_cast<int>(states.size());
    for (int t = 0; t < steps; ++t) {
      EXPECT_LE(bound.MinSteps(states[t].first, states[t].second), steps - t) << e << " " << t;
    }
    ratio += static_cast<double>(bound.MinSteps(states[0].first, states[0].second)) / steps;
  }
  return ratio / episodes;
}

TEST(MountainCarStepBoundTest, NeverExceedsTheStepsRealPoliciesTake) {
  const MountainCarStepBound bound = MountainCarStepBound::Compute(300, 300, 400);
  // Energy pumping: push the way the car moves (one of the fastest simple controllers).
  const double pumping = CheckAlongEpisodes(
      bound, [](std::span<const float> o, int) { return o[1] < 0.0f ? 0 : 2; }, 30);
  // A shifted pump and a random-ish switching policy.
  CheckAlongEpisodes(
      bound, [](std::span<const float> o, int) { return o[1] < 0.002f ? 0 : 2; }, 20);
  random::Pcg64 rng(3);
  CheckAlongEpisodes(
      bound,
      [&](std::span<const float> o, int) {
        return rng.NextDouble() < 0.2 ? static_cast<int>(rng.NextUint64() % 3)
                                      : (o[1] < 0.0f ? 0 : 2);
      },
      20);
  // Not vacuous: the bound is a good fraction of what the pump takes.
  EXPECT_GT(pumping, 0.5);
}

TEST(MountainCarStepBoundTest, FinerCellsGiveTighterBoundsAndTheGoalIsOneStep) {
  const MountainCarStepBound coarse = MountainCarStepBound::Compute(50, 50, 300);
  const MountainCarStepBound fine = MountainCarStepBound::Compute(400, 400, 300);
  for (double p : {-0.6, -0.5, -0.45, 0.0, 0.3}) {
    EXPECT_LE(coarse.MinSteps(p, 0.0), fine.MinSteps(p, 0.0)) << p;
  }
  EXPECT_EQ(fine.MinSteps(0.49, 0.05), 1);
  EXPECT_GT(fine.MinSteps(-0.5, 0.0), 20);  // the speed limit alone proves 15
  // The cap: distances beyond it are reported as cap + 1.
  const MountainCarStepBound capped = MountainCarStepBound::Compute(200, 200, 10);
  EXPECT_EQ(capped.MinSteps(-0.5, 0.0), 11);
  EXPECT_EQ(capped.cap(), 10);
}

}  // namespace
}  // namespace xrl::tune
